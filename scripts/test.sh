#!/usr/bin/env bash
# The whole test suite: set-up, optimized (GCC) build + ctest + a valgrind memcheck pass on
# its binary (scripts/memcheck.sh), then one clang-14 sanitizer tree (build-san: ASan+UBSan
# on everything, libFuzzer coverage on the libraries) that holds both the unit tests and
# the libFuzzer targets: its ctest without the cases that the Release tree covers (below),
# then short fuzz runs of its fuzz binaries. ctest runs
# serially: several cases share scratch files in the build tree, and the machine has 2
# cores anyway. Exit status is non-zero if anything fails.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
stamp() { echo "== [$(( $(date +%s) - start ))s] $*"; }

stamp "setup"
scripts/setup.sh

stamp "build (Release)"
scripts/build.sh build
stamp "ctest (Release)"
(cd build && ctest --output-on-failure --timeout 900)
stamp "memcheck (valgrind on the Release binary)"
scripts/memcheck.sh build

stamp "ThreadSanitizer: thread pool, split GEMMs, upsampled convs, models side by side"
scripts/tsan_pool.sh build

stamp "build (clang ASan+UBSan: unit tests + fuzz targets)"
# the GCC binary is the other build of cli.cross_compiler_replay (docs/reliability.md)
CC=clang-14 CXX=clang++-14 scripts/build.sh build-san -DLOADKIT_SANITIZE=ON -DLOADKIT_FUZZ=ON \
  -DLOADKIT_BUILD_TESTS=ON -DLOADKIT_BUILD_BENCH=OFF -DLOADKIT_REFERENCE_BINARY="$PWD/build/loadkit"
stamp "ctest (ASan+UBSan, unit tests)"
# Left to the Release tree, whose bits they check, because the sanitizers already run the
# same code in a cheaper case: GoldenParams.EveryAgentAfter200Updates (9 agents x 200
# updates, 63 s here; every agent's updates run in Agents/TrainPerAgent.*), and two of the
# four resume cases, cli.replay_episodes_across_resume (30 s) and TrainEpisodeLog.
# EvaluationEpisodesAndResumeToALongerBudget (26 s) - kill-and-resume stays here in
# Train.ResumeAfterSigkillIsBitIdentical and TrainEpisodeLog.KilledRunLogEqualsTheWholeRun.
# Likewise Train.SlimCheckpointRebuildsFromALogThatBeginsAfterStepZero (125 s under the
# sanitizers): the slim rebuild's code runs there in the two other Train.SlimCheckpoint* cases.
san_release_only='GoldenParams\.EveryAgentAfter200Updates|cli\.replay_episodes_across_resume'
san_release_only+='|TrainEpisodeLog\.EvaluationEpisodesAndResumeToALongerBudget'
san_release_only+='|Train\.SlimCheckpointRebuildsFromALogThatBeginsAfterStepZero'
# glibc's MALLOC_PERTURB_ does not reach ASan's allocator (which poisons memory itself)
san_release_only+='|cli\.malloc_perturb_gives_the_same_files'
# cli.environment_determinism compares bits of eleven runs of the same binary; the
# sanitizers add nothing to that but time.
san_release_only+='|cli\.environment_determinism'
# The browser cases (label browser: `loadkit view` pages in headless Chromium) too: the page
# generation runs under the sanitizers in the agent unit tests, the browser adds only time.
# The slurm label (cli.sweep_slurm_cluster: a one-node cluster and a 4-cell sweep, ~45 s in
# the Release tree) runs in the Release tree only: its daemons are Slurm's own binaries, and
# the sweep code it drives runs under the sanitizers in the cli and agent Sweep* cases.
(cd build-san && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  LOADKIT_REFERENCE_BINARY="$PWD/../build/loadkit" \
  ctest --output-on-failure --timeout 900 -LE 'slow|browser|slurm' -E "$san_release_only")

# Short deterministic fuzz runs (seed 1, a fixed execution count per target, at most
# LOADKIT_FUZZ_SECONDS each) from build-san's binaries; long exploratory runs:
# scripts/fuzz.sh TARGET SECONDS (its own tree, build-fuzz).
fuzz_runs() {
  case "$1" in
    trace_load) echo 200000 ;;
    arena_ops) echo 50000 ;;
    episode_log | run_text | sweep_manifest) echo 20000 ;;
    dataset) echo 500 ;;
    # each input builds a whole run (and slim rebuilds its replay): a few per second
    run_checkpoint) echo 20 ;;
    slim_checkpoint) echo 5 ;;
    # each input restores, draws and steps a rendered kitchen: ~50 per second under ASan
    python_state) echo 500 ;;
    *) echo 2000 ;;
  esac
}
if [ -x scripts/fuzz.sh ] && ls fuzz/*_fuzz.cc >/dev/null 2>&1; then
  for target in $(ls fuzz/*_fuzz.cc | xargs -n1 basename | sed 's/_fuzz.cc//'); do
    stamp "fuzz $target"
    scripts/fuzz.sh -B build-san "$target" "${LOADKIT_FUZZ_SECONDS:-60}" "$(fuzz_runs "$target")"
  done
fi
stamp "all tests passed"
