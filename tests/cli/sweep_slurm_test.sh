#!/usr/bin/env bash
# A one-node Slurm cluster on this machine (its own munged, slurmctld and slurmd, every file
# in a scratch directory), a 2 tasks x 2 agents x 1 seed sweep through it with two cells
# interrupted while they run (one by the time-limit warning, one by `scontrol requeue`),
# then the checks: every cell finished, the interrupted cells equal the same cells run by
# `loadkit sweep run` (metrics.csv and final weights), the report job wrote the report.
# The daemons this script started are stopped by pid whatever happens (trap).
#   tests/cli/sweep_slurm_test.sh LOADKIT SCRATCH_DIR     (ctest: cli.sweep_slurm_cluster)
# Exit 77 (ctest: skipped) with a message when Slurm or munge is not installed.
set -euo pipefail
L=$1
S=$2
start=$(date +%s)
say() { echo "[$(( $(date +%s) - start ))s] $*"; }
skip() { echo "SKIPPED: $*"; exit 77; }
fail() { echo "FAILED: $*"; exit 1; }

for b in munged slurmctld slurmd sbatch squeue scontrol scancel sinfo runuser python3; do
  command -v "$b" > /dev/null || skip "$b is not installed (scripts/setup.sh installs slurm-wlm and munge)"
done
[ "$(id -u)" -eq 0 ] || skip "a Slurm node daemon needs root (slurmd); run as root"
getent passwd munge > /dev/null || skip "no munge user (the munge package creates it)"

rm -rf "$S"
mkdir -p "$S"/state "$S"/spool "$S"/log "$S"/munge
pids=()
stop_daemons() {
  # jobs first, so no slurmstepd outlives its slurmd, then the daemons, by pid, newest first
  if [ -f "$S/slurm.conf" ] && [ ${#pids[@]} -ge 2 ]; then
    for j in $(squeue -h -o %A 2> /dev/null || true); do scancel "$j" 2> /dev/null || true; done
    for _ in $(seq 50); do [ -z "$(squeue -h 2> /dev/null)" ] && break; sleep 0.2; done
  fi
  for (( i=${#pids[@]}-1; i>=0; i-- )); do
    p=${pids[$i]}
    kill -TERM "$p" 2> /dev/null || continue
    for _ in $(seq 100); do kill -0 "$p" 2> /dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2> /dev/null || true
  done
}
trap stop_daemons EXIT

# pid of a daemon from its pid file (written once it runs)
pid_from() {
  for _ in $(seq 100); do [ -s "$1" ] && { cat "$1"; return; }; sleep 0.1; done
  fail "no pid file $1"
}

# munge with its own key and socket, as the munge user (a system munged is left alone)
chown munge:munge "$S/munge" && chmod 711 "$S/munge"
dd if=/dev/urandom of="$S/munge/munge.key" bs=1024 count=1 status=none
chown munge:munge "$S/munge/munge.key" && chmod 600 "$S/munge/munge.key"
runuser -u munge -- munged --socket="$S/munge/socket" --key-file="$S/munge/munge.key" \
  --pid-file="$S/munge/munged.pid" --log-file="$S/munge/munged.log" \
  --seed-file="$S/munge/munged.seed" || fail "munged did not start: $(cat "$S/munge/munged.log")"
pids+=("$(pid_from "$S/munge/munged.pid")")

# two free ports for this cluster's controller and node daemon
read -r ctld_port node_port < <(python3 -c 'import socket
s=[socket.socket() for _ in range(2)]
[x.bind(("127.0.0.1", 0)) for x in s]
print(*[x.getsockname()[1] for x in s])')
cat > "$S/slurm.conf" <<CONF
ClusterName=loadkit-test
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$node_port
AuthType=auth/munge
CredType=cred/munge
# cred_expire: a requeued job waits this long before it starts again (default 120 s)
AuthInfo=socket=$S/munge/socket,cred_expire=5
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$S/state
SlurmdSpoolDir=$S/spool
SlurmctldPidFile=$S/slurmctld.pid
SlurmdPidFile=$S/slurmd.pid
SlurmctldLogFile=$S/log/slurmctld.log
SlurmdLogFile=$S/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MailProg=/bin/true
SchedulerParameters=sched_interval=1,bf_interval=1,batch_sched_delay=0
ReturnToService=2
KillWait=15
MinJobAge=600
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$S/slurm.conf"
slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start: $(tail -3 "$S/log/slurmctld.log")"
pids+=("$(pid_from "$S/slurmctld.pid")")
slurmd -f "$SLURM_CONF" -N localhost || fail "slurmd did not start: $(tail -3 "$S/log/slurmd.log")"
pids+=("$(pid_from "$S/slurmd.pid")")
for _ in $(seq 300); do [ "$(sinfo -h -o %t 2> /dev/null)" = idle ] && break; sleep 0.1; done
[ "$(sinfo -h -o %t)" = idle ] || fail "the node did not come up: $(sinfo 2>&1)"
say "cluster up (munged, slurmctld, slurmd: pids ${pids[*]})"

tiny="--preset tiny --steps 2000 --eval-every 500 --eval-frames 60 --learn-start 200 --replay 1024 --sil 1024"
# shellcheck disable=SC2086
"$L" sweep plan --tasks fill-cup,toast-bread --agents oracle,aodqn --seeds 1 $tiny --out "$S/sweep"
out=$("$L" sweep slurm "$S/sweep" --partition test --time 00:10:00 --max-parallel 2 --slim)
echo "$out"
array=$(echo "$out" | sed -n 's/^submitted job array \([0-9]*\) .*/\1/p')
report=$(echo "$out" | sed -n 's/.* report job \([0-9]*\) .*/\1/p')
[ -n "$array" ] && [ -n "$report" ] || fail "no job ids in: $out"

# cells 0 and 1 run first (at most 2 at once); interrupt both once they have a checkpoint
for c in fill-cup-oracle-1 fill-cup-aodqn-1; do
  for _ in $(seq 600); do [ -f "$S/sweep/$c/checkpoint.bin" ] && break; sleep 0.1; done
  [ -f "$S/sweep/$c/checkpoint.bin" ] || fail "$c wrote no checkpoint: $(tail -3 "$S"/sweep/logs/*)"
done
# cell 1: the time-limit warning sweep.sbatch asks for (SIGUSR1 to the batch shell). scancel
# retries while the job is in transition and would signal the requeued job again: it is
# stopped once the cell has requeued itself.
scancel --batch --signal=USR1 "${array}_1" > /dev/null 2>&1 &
usr1=$!
# cell 0: requeued from outside (what preemption does)
scontrol requeue "${array}_0"
for _ in $(seq 200); do
  grep -q 'requeued' "$S/sweep/logs/slurm-${array}_1.out" 2> /dev/null && break
  sleep 0.1
done
kill "$usr1" 2> /dev/null || true
wait "$usr1" 2> /dev/null || true
say "cell 1 sent SIGUSR1 (requeued itself), cell 0 requeued"

for _ in $(seq 1200); do
  [ -z "$(squeue -h -j "$array,$report" 2> /dev/null)" ] && break
  sleep 0.1
done
[ -z "$(squeue -h -j "$array,$report")" ] || fail "jobs still queued: $(squeue)"
say "array and report job ended"

"$L" sweep status "$S/sweep"
"$L" sweep status "$S/sweep" | grep -q '^4 cells: 4 done, 0 running, 0 failed, 0 pending$' ||
  fail "not every cell is done"
# --slim: each array task slimmed its cell once it was done
for c in fill-cup-oracle-1 fill-cup-aodqn-1 toast-bread-oracle-1 toast-bread-aodqn-1; do
  [ -f "$S/sweep/logs/$c.slim" ] || fail "$c was not slimmed: $(tail -3 "$S/sweep/logs/$c.log")"
  [ "$(grep -c 'slims its checkpoint' "$S/sweep/logs/$c.log")" -eq 1 ] || fail "$c: not one slim"
done
for c in 0 1; do
  scontrol show job "${array}_$c" | grep -q 'Restarts=1' || fail "cell $c was not requeued: $(scontrol show job "${array}_$c")"
done
grep -q 'cell 1 stopped before the time limit; requeued' "$S/sweep/logs/slurm-${array}_1.out" ||
  fail "cell 1 did not requeue itself: $(cat "$S/sweep/logs/slurm-${array}_1.out")"
for c in fill-cup-oracle-1 fill-cup-aodqn-1; do
  grep -q 'resumes' "$S/sweep/logs/$c.log" || fail "$c did not resume: $(cat "$S/sweep/logs/$c.log")"
done
# every start and resume ran with the CPUs Slurm gave the cell (--cpus-per-task, default 1)
for c in fill-cup-oracle-1 fill-cup-aodqn-1 toast-bread-oracle-1 toast-bread-aodqn-1; do
  grep '^== loadkit sweep: cell .* \(starts\|resumes\) at ' "$S/sweep/logs/$c.log" | grep -vq -- '--threads 1 ==$' &&
    fail "$c ran with another thread count: $(grep '^== ' "$S/sweep/logs/$c.log")"
done
scontrol show job "$report" | grep -q 'ExitCode=0:0' || fail "report job: $(scontrol show job "$report")"
[ -s "$S/sweep/report/report.md" ] || fail "no report/report.md"
ls "$S/sweep/report/plot_fill-cup.png" "$S/sweep/report/plot_toast-bread.png" > /dev/null

# the same two cells on this machine, uninterrupted, give the same bits
# shellcheck disable=SC2086
"$L" sweep plan --tasks fill-cup --agents oracle,aodqn --seeds 1 $tiny --out "$S/local" > /dev/null
"$L" sweep run "$S/local" --jobs 2 > /dev/null 2>&1 || fail "local sweep run failed"
for c in fill-cup-oracle-1 fill-cup-aodqn-1; do
  # metrics.csv without its last column (steps_per_sec: wall time)
  a=$(sed 's/,[^,]*$//' "$S/sweep/$c/metrics.csv")
  b=$(sed 's/,[^,]*$//' "$S/local/$c/metrics.csv")
  [ "$a" = "$b" ] || fail "$c: metrics.csv differs from the local run"
  [ "$(wc -l < "$S/sweep/$c/metrics.csv")" -eq 5 ] || fail "$c: not 4 rows"
  wa=$(sed 's/.* weights \([0-9a-f]*\).*/\1/' "$S/sweep/$c/summary.txt")
  wb=$(sed 's/.* weights \([0-9a-f]*\).*/\1/' "$S/local/$c/summary.txt")
  [ -n "$wa" ] && [ "$wa" = "$wb" ] || fail "$c: weights $wa on Slurm, $wb locally"
  say "$c: requeued on Slurm = run locally (weights $wa)"
done
say "slurm sweep ok"
