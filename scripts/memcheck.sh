#!/usr/bin/env bash
# Memcheck pass (part of scripts/test.sh): valgrind's memcheck on the Release binary over
# the paths that write files or hash buffers: a short training run with checkpoint writes,
# a slim copy (replay rebuilt and checked against the checkpoint), a trace record + replay,
# a checkpoint-policy trace, and a small dataset build. Fails if memcheck reports any
# error, naming the kinds; the ones this pass exists for are uninitialised bytes passed to
# a system call ("Syscall param write(buf) points to uninitialised byte(s)": memory that
# was never written reaching a file) and "Conditional jump or move depends on uninitialised
# value(s)" (a decision taken on such memory).
#
#   scripts/memcheck.sh [BUILD_DIR]        # default build/; logs kept in BUILD_DIR/memcheck
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
L="$PWD/$build/loadkit"
logs="$PWD/$build/memcheck"
rm -rf "$logs"
mkdir -p "$logs"
cd "$logs"

failed=0
# --track-origins names the allocation an uninitialised value came from (about 2x slower);
# leaks are not this pass's concern (the sanitizer tree runs LeakSanitizer).
vg() {
  local name="$1"
  shift
  local t0=$SECONDS rc=0
  valgrind --tool=memcheck --error-exitcode=99 --leak-check=no --track-origins=yes \
    --log-file="$name.log" "$L" "$@" > "$name.out" 2>&1 || rc=$?
  local errors
  errors=$(sed -n 's/^==[0-9]*== ERROR SUMMARY: \([0-9]*\) errors.*/\1/p' "$name.log" | tail -1)
  echo "memcheck $name: exit $rc, ${errors:-?} errors, $((SECONDS - t0)) s"
  if [ "$rc" -ne 0 ] || [ "${errors:-1}" != 0 ]; then
    failed=1
    grep -E 'uninitialised|Invalid (read|write)|Mismatched|overlap|Syscall param' "$name.log" |
      sed 's/^==[0-9]*== //' | sort | uniq -c | sed "s/^/  $name: /" || true
    grep -m 12 -A 10 -E 'uninitialised|Invalid' "$name.log" | sed "s/^/  $name| /" || true
    tail -n 3 "$name.out" | sed "s/^/  $name (output)| /"
  fi
}

# 160 steps of a LOAD agent (object records in the replay ring), two updates (memcheck
# makes an update of the learner take seconds) and a checkpoint at each of the two
# evaluations
vg train train --task fill-cup --agent load --preset tiny --seed 3 --steps 160 \
  --eval-every 80 --eval-frames 10 --learn-start 140 --update-every 10 \
  --replay 1024 --sil 1024 --out run --quiet
vg slim slim run --out run-slim
vg record record --task cook-potato --seed 7 --steps 200 --out cook.trace
vg replay replay cook.trace
vg record-checkpoint record --policy run/checkpoint.bin --seed 4 --steps 100 --out agent.trace
vg dataset dataset --kitchens 1 --max-sequences 2 --random-samples 20 --stride 4 \
  --out small.lkds

if [ "$failed" -ne 0 ]; then
  echo "memcheck: FAILED (logs in $logs)"
  exit 1
fi
echo "memcheck: 0 errors"
