# The run the CLI damage tests take apart, shared so that they damage the same files.
#   set -eu; . "$(dirname "$0")/small_run.sh"     # in a test called as: TEST LOADKIT WORKDIR
# Sets L (the loadkit binary) and W (the work directory), empties W, enters it and trains
# ./run: fill-cup, oracle agent, 600 steps, evaluations at 300 and 600, so run/ holds
# episodes.bin, metrics.csv, config.txt and checkpoint.bin.
L="$1"
W="$2"
rm -rf "$W"
mkdir -p "$W"
cd "$W"
"$L" train --task fill-cup --agent oracle --preset tiny --seed 2 --steps 600 --eval-every 300 \
  --eval-frames 100 --learn-start 20 --update-every 8 --replay 1024 --sil 1024 --out run \
  --quiet > /dev/null
