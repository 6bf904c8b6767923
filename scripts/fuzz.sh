#!/usr/bin/env bash
# Builds one libFuzzer target with clang (ASan+UBSan) and runs it:
#   scripts/fuzz.sh [-B DIR] TARGET SECONDS [RUNS]
# DIR is the build tree (default build-fuzz, configured here with the fuzz targets only if
# it has no CMakeCache.txt yet). scripts/test.sh passes -B build-san, its one clang tree
# with the unit tests and the fuzz targets, which it has already built; any tree given
# must have been configured with -DLOADKIT_FUZZ=ON.
# With RUNS the run is deterministic: libFuzzer's -seed=1 and at most RUNS executions
# (SECONDS stays an upper bound), which is how scripts/test.sh runs it: a fresh machine
# then repeats exactly the mutation sequence that was checked here.
# Seeds come from fuzz/corpus/TARGET (copied to DIR/corpus/TARGET, so the committed corpus
# stays as it is); a crash leaves its input in DIR/artifacts/TARGET/ and exits non-zero.
# Commit such an input to fuzz/regressions/TARGET/ with the fix: ctest then replays it forever.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=build-fuzz
if [ "${1:-}" = "-B" ]; then
  dir="${2:?usage: scripts/fuzz.sh [-B DIR] TARGET SECONDS [RUNS]}"
  shift 2
fi
target="${1:?usage: scripts/fuzz.sh [-B DIR] TARGET SECONDS [RUNS]}"
seconds="${2:-30}"
runs="${3:-}"
[ -f "fuzz/${target}_fuzz.cc" ] || { echo "fuzz.sh: no target fuzz/${target}_fuzz.cc" >&2; exit 2; }
if [ ! -f "$dir/CMakeCache.txt" ]; then
  CC=clang-14 CXX=clang++-14 cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release -DLOADKIT_FUZZ=ON \
    -DLOADKIT_BUILD_TESTS=OFF -DLOADKIT_BUILD_BENCH=OFF > "$dir.configure.log" 2>&1 || {
    cat "$dir.configure.log"; exit 1; }
fi
grep -q '^LOADKIT_FUZZ:BOOL=ON$' "$dir/CMakeCache.txt" || {
  echo "fuzz.sh: $dir is not a fuzz tree (configure it with -DLOADKIT_FUZZ=ON)" >&2; exit 2; }
cmake --build "$dir" -j "$(nproc)" --target "${target}_fuzz" > "$dir/build-${target}.log" 2>&1 || {
  tail -50 "$dir/build-${target}.log"; exit 1; }
work="$dir/corpus/${target}"
art="$dir/artifacts/${target}"
mkdir -p "$work" "$art"
[ -d "fuzz/corpus/${target}" ] && cp -n fuzz/corpus/"${target}"/* "$work"/ 2>/dev/null || true
ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  "$dir/fuzz/${target}_fuzz" -max_total_time="$seconds" -rss_limit_mb=2048 -print_final_stats=1 \
  ${runs:+-runs="$runs" -seed=1} \
  -artifact_prefix="$art/" "$work" 2>&1 | tail -15
