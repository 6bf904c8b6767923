#!/usr/bin/env bash
# ThreadSanitizer on the learner's thread pool: builds the pool, the split GEMMs, the COBRA
# decoder's upsampled convs, the direct convolutions and two models side by side with
# their tests (tests/nets/{thread_pool,gemm,upsampled_conv,direct_conv,side_by_side}_test.cc)
# under clang-14
# -fsanitize=thread and runs them; any data race fails. Needs a configured Release tree
# for the generated build_info.h: scripts/tsan_pool.sh [RELEASE_BUILD_DIR] (default build).
# A separate small binary because the ASan tree cannot also carry TSan.
set -euo pipefail
cd "$(dirname "$0")/.."
release="${1:-build}"
out="${release}-tsan"
mkdir -p "$out"
# arena/heap_redirect.cc replaces operator new and delete, as TSan's runtime does; nothing
# here redirects the heap, so the one hook Arena calls (forgetting an arena) is a no-op.
printf '%s\n' 'namespace arena { class Arena; void forget_redirect_arena(const Arena*) {} }' \
  > "$out/no_heap_redirect.cc"
clang++-14 -std=c++17 -O1 -g -fsanitize=thread -march=x86-64-v3 -ffp-contract=off \
  -DLOADKIT_SANITIZE=1 -DEIGEN_RUNTIME_NO_MALLOC -DEIGEN_DONT_PARALLELIZE -DEIGEN_FAST_MATH=0 \
  -DEIGEN_STACK_ALLOCATION_LIMIT=2097152 -I. -I"$release/generated" -isystem /usr/include/eigen3 \
  nets/thread_pool.cc nets/gemm.cc nets/layers.cc nets/params.cc nets/models.cc \
  nets/upsampled_conv.cc nets/direct_conv.cc nets/direct_conv_backward.cc nets/im2col.cc \
  arena/arena.cc \
  "$out/no_heap_redirect.cc" \
  arena/alloc_counter.cc \
  engine/rng.cc engine/detmath.cc engine/fingerprint.cc engine/hash.cc \
  tests/nets/thread_pool_test.cc tests/nets/gemm_test.cc \
  tests/nets/upsampled_conv_test.cc tests/nets/direct_conv_test.cc \
  tests/nets/side_by_side_test.cc \
  -lgtest -lgtest_main -lpthread -o "$out/pool_tsan_tests"
# The allocation-count test is left to the Release and ASan trees: under TSan the counter
# sees allocations through TSan's malloc hooks, which it calls more than once for some
# mallocs on fresh threads (observed: 2 of 12 runs counted 32 for 16); TSan is here for races.
TSAN_OPTIONS="halt_on_error=1 abort_on_error=1" "$out/pool_tsan_tests" \
  --gtest_filter='-ThreadPool.RegionsDoNotAllocateAndWorkersAllocationsAreCounted'
