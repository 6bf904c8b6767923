#!/usr/bin/env bash
# Regenerates the committed golden hashes after an INTENTIONAL change:
#   tests/kitchen/golden/random_policy_layout{1,2}.txt  kitchen dynamics, RNG use, random policy,
#                                            renderer, in each layout
#   tests/agent/golden/params_200_updates.txt  layers, losses, Adam, sampling, replay, agents
#   scripts/regen_golden.sh [BUILDDIR]        (default: build)
# It builds kitchen_tests and agent_tests and runs the golden tests with
# LOADKIT_REGEN_GOLDEN=1, which rewrites the files (via .tmp + rename). Review the diff and
# commit it together with the change that caused it.
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-build}"
[ -f "$dir/CMakeCache.txt" ] || cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$dir" -j 2 --target kitchen_tests agent_tests
LOADKIT_REGEN_GOLDEN=1 "$dir/tests/kitchen_tests" --gtest_filter='Golden.RandomPolicy*'
LOADKIT_REGEN_GOLDEN=1 "$dir/tests/agent_tests" --gtest_filter='GoldenParams.EveryAgent*'
git --no-pager diff --stat -- tests/kitchen/golden/ tests/agent/golden/ || true
