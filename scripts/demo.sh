#!/usr/bin/env bash
# The main job: set up, build, train LOAD (compact preset) on the default task with a
# progress bar and, on the second core, the ground-truth oracle as the reference line;
# then write one report (tables + plots with both agents) and say where it is.
#
#   scripts/demo.sh              # toast-bread: load and oracle 60,000 frames each (docs/agent.md)
#   DEMO_TASK=fill-cup DEMO_STEPS=100000 scripts/demo.sh
#   DEMO_ORACLE=0 scripts/demo.sh   # load alone
#
# Ctrl-C (or kill) stops each run with a checkpoint at the step it had reached; the demo
# run again continues each from there; a finished run is started afresh.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh build
./build/loadkit version

task="${DEMO_TASK:-toast-bread}"
steps="${DEMO_STEPS:-60000}"
oracle_steps="${DEMO_ORACLE_STEPS:-60000}"
with_oracle="${DEMO_ORACLE:-1}"
out="runs/demo-load-${task}"
oracle_out="runs/demo-oracle-${task}"
report="runs/demo-${task}-report"
mkdir -p runs

# train DIR MODE ARGS...: resumes DIR when it holds an unfinished run, else starts it
# afresh with ARGS. MODE "progress": in the foreground with the progress bar; "background":
# quiet, and loadkit replaces the background subshell (exec), so that $! is loadkit itself.
train() {
  local dir="$1" mode="$2" quiet=() run=()
  shift 2
  if [ "$mode" = background ]; then
    quiet=(--quiet)
    run=(exec)
  fi
  if [ -f "$dir/checkpoint.bin" ] && [ ! -f "$dir/summary.txt" ]; then
    echo "demo: resuming $dir"
    "${run[@]}" ./build/loadkit train --resume "$dir" "${quiet[@]}"
  else
    rm -rf "$dir"
    "${run[@]}" ./build/loadkit train "$@" "${quiet[@]}" --out "$dir"
  fi
}

# Both runs: the results protocol (one update per 4 frames, lr 1e-4, tau 0.005: the
# settings under which the agents learn at this budget, docs/agent.md "Protocols"),
# epsilon 1 -> 0.1 over the first 48,000 frames, evaluation every 10,000 frames for 2,000,
# replay 120,000 and SIL 40,000 frames; in kitchen layout 1 with the pixel-count listing,
# the kitchen this budget was measured in (in layout 2 with the pixel box, load's
# evaluation is still 0 at 60,000 frames: docs/agent.md "Demo budget").
# eps_fraction S: 48,000 / S, with 9 significant digits (the float the trainer keeps,
# exactly; awk's print gives 6).
eps_fraction() { awk -v s="$1" 'BEGIN { f = 48000 / s; printf "%.9g", (f < 1 ? f : 1) }'; }
common=(--preset compact --seed 1 --protocol results --layout 1 --visibility rendered
  --eval-every 10000 --eval-frames 2000 --replay 120000 --sil 40000)

oracle_pid=""
# SIGTERM: the oracle writes its checkpoint at the current step and exits; wait for it
stop_oracle() {
  if [ -n "$oracle_pid" ]; then
    kill "$oracle_pid" 2>/dev/null || true
    wait "$oracle_pid" 2>/dev/null || true
  fi
}
trap stop_oracle EXIT
if [ "$with_oracle" != 0 ]; then
  # The reference: the oracle sees each object's 14 ground-truth features instead of its
  # patch (docs/results.md "Tuning at the demo budget", run O1: every evaluation episode
  # successful from 60K frames; O1 ran without the SIL return bound).
  echo "demo: oracle reference in the background, log $oracle_out.log"
  train "$oracle_out" background --task "$task" --agent oracle "${common[@]}" --no-sil-bound \
    --steps "$oracle_steps" --epsilon-fraction "$(eps_fraction "$oracle_steps")" \
    > "$oracle_out.log" 2>&1 &
  oracle_pid=$!
fi

# LOAD from pixels (docs/agent.md "Demo budget"): the protocol's object-model temperature
# 0.05 and SIL return bound, with which it learns toast-bread in this budget
# (docs/results.md "SIL return bound", run S2: every evaluation episode successful at 60K).
train "$out" progress --task "$task" --agent load "${common[@]}" \
  --steps "$steps" --epsilon-fraction "$(eps_fraction "$steps")"

runs_to_report=("$out")
if [ -n "$oracle_pid" ]; then
  echo "demo: waiting for the oracle reference ($oracle_out.log)"
  if ! wait "$oracle_pid"; then
    oracle_pid=""
    echo "demo: the oracle run failed: $(tail -n 1 "$oracle_out.log")" >&2
    exit 1
  fi
  oracle_pid=""
  tail -n 1 "$oracle_out.log"
  runs_to_report+=("$oracle_out")
fi
./build/loadkit report "${runs_to_report[@]}" --out "$report"
echo
echo "demo: metrics   $out/metrics.csv"
if [ "$with_oracle" != 0 ]; then echo "demo: metrics   $oracle_out/metrics.csv (oracle reference)"; fi
echo "demo: report    $report/report.md"
echo "demo: plot      $report/plot_${task}.png (evaluation, epsilon 0.1, network frozen)"
echo "demo: plot      $report/plot_${task}_training.png (training episodes, while learning)"
echo "demo: evaluate  ./build/loadkit eval --checkpoint $out/checkpoint.bin --episodes 20"
# One evaluation episode of the trained agent, step by step in a browser (docs/viewer.md).
./build/loadkit view "$out" --last-evaluation --out "$out/episode.html" > /dev/null
echo "demo: viewer    $out/episode.html (its last evaluation episode; open it in a browser)"
