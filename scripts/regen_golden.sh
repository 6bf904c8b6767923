#!/usr/bin/env bash
# Regenerates the committed golden hashes after an INTENTIONAL change of the kitchen's
# dynamics, RNG use, random policy or renderer:
#   scripts/regen_golden.sh [BUILDDIR]        (default: build)
# It builds kitchen_tests and runs the golden test with LOADKIT_REGEN_GOLDEN=1, which
# rewrites tests/kitchen/golden/random_policy.txt (via .tmp + rename). Review the diff and
# commit it together with the change that caused it.
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-build}"
[ -f "$dir/CMakeCache.txt" ] || cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$dir" -j 2 --target kitchen_tests
LOADKIT_REGEN_GOLDEN=1 "$dir/tests/kitchen_tests" --gtest_filter='Golden.RandomPolicy*'
git --no-pager diff --stat -- tests/kitchen/golden/ || true
