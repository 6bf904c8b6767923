#!/usr/bin/env bash
# The main job: set-up, build, then train LOAD on the default task with progress, and
# write the report and plot. (Until the agent lands this prints what exists.)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh build
./build/loadkit version
echo "demo: the training job arrives with the agent (issue 6); this build has: $(./build/loadkit --help | sed -n '/Subcommands:/,$p' | tail -n +2 | awk '{print $1}' | tr '\n' ' ')"
