#!/usr/bin/env bash
# Builds one libFuzzer target with clang (ASan+UBSan) and runs it:
#   scripts/fuzz.sh TARGET SECONDS [RUNS]
# With RUNS the run is deterministic: libFuzzer's -seed=1 and at most RUNS executions
# (SECONDS stays an upper bound), which is how scripts/test.sh runs it: a fresh machine
# then repeats exactly the mutation sequence that was checked here.
# Seeds come from fuzz/corpus/TARGET (copied, so the committed corpus stays as it is);
# a crash leaves its input in build-fuzz/artifacts/TARGET/ and exits non-zero. Commit such
# an input to fuzz/regressions/TARGET/ with the fix: ctest then replays it forever.
set -euo pipefail
cd "$(dirname "$0")/.."
target="${1:?usage: scripts/fuzz.sh TARGET SECONDS}"
seconds="${2:-30}"
runs="${3:-}"
[ -f "fuzz/${target}_fuzz.cc" ] || { echo "fuzz.sh: no target fuzz/${target}_fuzz.cc" >&2; exit 2; }
if [ ! -f build-fuzz/CMakeCache.txt ]; then
  CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=Release -DLOADKIT_FUZZ=ON \
    -DLOADKIT_BUILD_TESTS=OFF -DLOADKIT_BUILD_BENCH=OFF > build-fuzz.configure.log 2>&1 || {
    cat build-fuzz.configure.log; exit 1; }
fi
cmake --build build-fuzz -j "$(nproc)" --target "${target}_fuzz" > build-fuzz/build-${target}.log 2>&1 || {
  tail -50 build-fuzz/build-${target}.log; exit 1; }
work="build-fuzz/corpus/${target}"
art="build-fuzz/artifacts/${target}"
mkdir -p "$work" "$art"
[ -d "fuzz/corpus/${target}" ] && cp -n fuzz/corpus/"${target}"/* "$work"/ 2>/dev/null || true
ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  "build-fuzz/fuzz/${target}_fuzz" -max_total_time="$seconds" -rss_limit_mb=2048 -print_final_stats=1 \
  ${runs:+-runs="$runs" -seed=1} \
  -artifact_prefix="$art/" "$work" 2>&1 | tail -15
