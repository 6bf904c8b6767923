#!/bin/sh
# Every byte a command writes was written first (docs/reliability.md "Files"): the same
# tiny training run, slim copy, trace and dataset made twice, once with glibc filling fresh
# heap memory with 0x5a (MALLOC_PERTURB_=165), give the same bytes; the checkpoints differ
# at most in their wall-clock field (TrainState::seconds, 8 bytes) and the checksum of the
# section holding it (8 bytes), metrics.csv only in its steps_per_sec column. A slim copy
# then resumes under MALLOC_PERTURB_ (its rebuilt replay and SIL buffers must match the
# stored summaries).
#   tests/cli/malloc_perturb_files_test.sh LOADKIT WORKDIR
set -eu
L="$1"
W="$2"
rm -rf "$W"
mkdir -p "$W"
cd "$W"
run="train --task fill-cup --agent load --preset tiny --seed 3 --steps 3000 --eval-every 500
     --eval-frames 520 --learn-start 200 --update-every 4 --replay 1024 --sil 1024 --quiet"
"$L" $run --out a > /dev/null
MALLOC_PERTURB_=165 "$L" $run --out b > /dev/null

# the checkpoints: the differing bytes fit in at most two 8-byte spans (seconds, unaligned
# in the file, and its section checksum)
only_wall_clock() {
  cmp -l "$1" "$2" | awk -v f="$1" '
    { off = $1 - 1; if (n == 0 || off - start >= 8) { start = off; n++ } }
    END { if (n > 2) { print f ": " NR " bytes differ in " n " spans"; exit 1 } }'
}
only_wall_clock a/checkpoint.bin b/checkpoint.bin
cmp a/episodes.bin b/episodes.bin
cmp a/config.txt b/config.txt
cut -d, -f1-10 a/metrics.csv > a.metrics
cut -d, -f1-10 b/metrics.csv > b.metrics
cmp a.metrics b.metrics

# slim copies, made with and without perturbation
"$L" slim a --out a_slim > /dev/null
MALLOC_PERTURB_=165 "$L" slim b --out b_slim > /dev/null
only_wall_clock a_slim/checkpoint.bin b_slim/checkpoint.bin
cmp a_slim/episodes.bin b_slim/episodes.bin
# a slim copy resumes when fresh heap memory differs
MALLOC_PERTURB_=165 "$L" train --resume a_slim --steps 3500 --quiet > /dev/null
test -f a_slim/summary.txt

# a trace recorded by the checkpoint's agent, and a small dataset
"$L" record --policy a/checkpoint.bin --seed 4 --steps 300 --out a.trace > /dev/null
MALLOC_PERTURB_=165 "$L" record --policy a/checkpoint.bin --seed 4 --steps 300 --out b.trace > /dev/null
cmp a.trace b.trace
ds="dataset --seed 2 --random-samples 40 --max-sequences 6 --stride 9 --kitchens 2"
"$L" $ds --out a.lkds > /dev/null
MALLOC_PERTURB_=165 "$L" $ds --out b.lkds > /dev/null
cmp a.lkds b.lkds
echo perturb-ok
