#!/bin/sh
# `train --resume` on a damaged episode log (docs/reliability.md "Files"): damage before the
# tail (a flipped bit, a changed index or action count, a truncation inside a record the
# checkpoint counts) and a missing log are refused in one line and leave episodes.bin as it
# was; a torn tail (what a kill mid-write leaves) is cut, said in one line, and the run goes on.
#   tests/cli/episode_log_damage_test.sh LOADKIT WORKDIR
set -eu
. "$(dirname "$0")/small_run.sh"
# version 3 header: magic 8, version 4, config flags 4, trace header 108, agent 32,
# preset 32, checksum 8; record 0 follows
head=188
flip() {  # flip bit 2 of byte $2 of file $1
  b=$(od -An -tu1 -j "$2" -N1 "$1" | tr -d ' ')
  printf "\\$(printf %o $((b ^ 4)))" | dd of="$1" bs=1 seek="$2" conv=notrunc 2> /dev/null
}
refused() {  # $1: case name; the copy in dir $1 must be refused with one line, log unchanged
  cp "$1/episodes.bin" "$1.before" 2> /dev/null || : > "$1.before"
  if "$L" train --resume "$1" --quiet > /dev/null 2> "$1.err"; then
    echo "$1: accepted"; exit 1
  fi
  test "$(wc -l < "$1.err")" -eq 1 || { echo "$1: not one line"; cat "$1.err"; exit 1; }
  grep -q "episodes.bin" "$1.err" || { echo "$1: does not name the log"; exit 1; }
  if [ -f "$1/episodes.bin" ]; then cmp "$1/episodes.bin" "$1.before"; fi
}
copy() { rm -rf "$1"; cp -r run "$1"; }

copy flipped_action;  flip flipped_action/episodes.bin $((head + 48 + 3));  refused flipped_action
copy flipped_seed;    flip flipped_seed/episodes.bin $((head + 24));        refused flipped_seed
copy changed_index;   flip changed_index/episodes.bin $((head + 4));        refused changed_index
copy changed_count;   flip changed_count/episodes.bin $((head + 12));       refused changed_count
copy truncated;       truncate -s $((head + 30)) truncated/episodes.bin;     refused truncated
copy missing;         rm missing/episodes.bin;                              refused missing

# a torn tail: half a record after the complete ones is cut and reported, the run continues
copy torn
head -c 30 /dev/zero >> torn/episodes.bin
"$L" train --resume torn --steps 700 --quiet > /dev/null 2> torn.err
grep -q "cut a torn last record (30 bytes" torn.err || { echo "torn: not reported"; cat torn.err; exit 1; }
test "$(wc -l < torn.err)" -eq 1
test -f torn/summary.txt
echo log-damage-ok
