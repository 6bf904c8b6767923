#!/usr/bin/env bash
# The main job: set up, build, train LOAD (compact preset) on the default task with a
# progress bar, then write the report (tables + plot) and say where it is.
#
#   scripts/demo.sh              # default task toast-bread, 120,000 frames (docs/agent.md)
#   DEMO_TASK=fill-cup DEMO_STEPS=100000 scripts/demo.sh
#
# A demo that was interrupted (Ctrl-C, kill) continues from its last checkpoint when run
# again; a finished one is started afresh.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh build
./build/loadkit version

task="${DEMO_TASK:-toast-bread}"
steps="${DEMO_STEPS:-120000}"
out="runs/demo-load-${task}"
mkdir -p runs
if [ -f "$out/checkpoint.bin" ] && [ ! -f "$out/summary.txt" ]; then
  echo "demo: resuming $out"
  ./build/loadkit train --resume "$out"
else
  rm -rf "$out"
  # Budget (docs/agent.md "Demo budget"): an update every 8 frames, evaluation every
  # 10,000 frames for 2,000 frames, buffers sized to the budget.
  ./build/loadkit train --task "$task" --agent load --preset compact --seed 1 \
    --steps "$steps" --update-every 8 --eval-every 10000 --eval-frames 2000 \
    --replay "$steps" --sil $((steps / 3)) --out "$out"
fi
./build/loadkit report "$out" --out "$out/report"
echo
echo "demo: metrics   $out/metrics.csv"
echo "demo: report    $out/report/report.md"
echo "demo: plot      $out/report/plot_${task}.png (evaluation, epsilon 0.1, network frozen)"
echo "demo: plot      $out/report/plot_${task}_training.png (training episodes, while learning)"
echo "demo: evaluate  ./build/loadkit eval --checkpoint $out/checkpoint.bin --episodes 20"
