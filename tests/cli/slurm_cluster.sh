#!/usr/bin/env bash
# decm sweep --slurm against a real single-node Slurm on localhost (Debian's slurm-wlm
# and munge, started here with a minimal configuration and stopped at the end): the
# array is submitted with sbatch, every task runs its member, and the same command then
# gathers sweep.csv, with the hashes a local sweep gives; a task warned before its time
# limit checkpoints, is requeued by Slurm and resumes to the same hash. Needs root (the daemons) and
# the packages (.ci/setup installs them); without them it says so and fails.
source "$(dirname "$0")/common.sh"
[ "$(id -u)" -eq 0 ] || fail "needs root to start munged, slurmctld and slurmd"
for p in munged slurmctld slurmd sbatch squeue; do command -v $p > /dev/null || [ -x /usr/sbin/$p ] || fail "no $p (apt-get install slurm-wlm munge)"; done
C="$WORK/slurm"
mkdir -p "$C/state" "$C/spool" "$C/log" "$C/munge"
host=$(hostname -s)
cpus=$(nproc)
cat > "$C/slurm.conf" <<CONF
ClusterName=decm-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
AuthInfo=socket=$C/munge/munge.socket
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
ReturnToService=2
SlurmctldPidFile=$C/slurmctld.pid
SlurmdPidFile=$C/slurmd.pid
SlurmdSpoolDir=$C/spool
StateSaveLocation=$C/state
SlurmUser=root
SlurmdUser=root
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SlurmctldLogFile=$C/log/slurmctld.log
SlurmdLogFile=$C/log/slurmd.log
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=decm Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$C/slurm.conf"
stop_daemons() {
  local pids=()
  for f in "$C/slurmd.pid" "$C/slurmctld.pid" "$C/munge/munged.pid"; do [ -f "$f" ] && pids+=("$(cat "$f")"); done
  [ ${#pids[@]} -gt 0 ] && kill "${pids[@]}" 2> /dev/null
  # gone before the directory goes (and before a next run wants the ports)
  for _ in $(seq 1 40); do
    local alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2> /dev/null && alive=1; done
    [ $alive -eq 0 ] && break
    sleep 0.25
  done
  rm -rf "$WORK"
}
trap stop_daemons EXIT
/usr/sbin/munged --force --socket="$C/munge/munge.socket" --pid-file="$C/munge/munged.pid" \
  --log-file="$C/munge/munged.log" --seed-file="$C/munge/seed" || fail "munged did not start"
/usr/sbin/slurmctld -f "$C/slurm.conf" || fail "slurmctld did not start: $(tail -5 "$C/log/slurmctld.log")"
/usr/sbin/slurmd -f "$C/slurm.conf" || fail "slurmd did not start: $(tail -5 "$C/log/slurmd.log")"
for _ in $(seq 1 60); do sinfo -h -o %T 2> /dev/null | grep -q idle && break; sleep 0.5; done
sinfo -h -o %T | grep -q idle || fail "the node is not idle: $(sinfo 2>&1) $(tail -5 "$C/log/slurmd.log")"

cat > "$WORK/s.toml" <<TOML
preset = "table1-paper"
threads = 1
steps = 3000
set = ["pack.rows=4", "pack.bottom_row=40", "backstop.step_m=0.05", "backstop.foot_radius_m=76"]
[vary]
"base.mu,left.mu,backstop.mu" = [0.2, 1.0]
"material.mu" = [0.5, 0.8]
TOML
D="$WORK/out"
"$DECM" sweep "$WORK/s.toml" --out "$D" --slurm --cpus 1 --time 0:10:00 > "$WORK/submit.log" 2>&1 ||
  fail "--slurm: $(cat "$WORK/submit.log")"
job=$(sed -n 's/^Submitted batch job \([0-9]*\).*/\1/p' "$WORK/submit.log")
[ -n "$job" ] || fail "no job id: $(cat "$WORK/submit.log")"
for _ in $(seq 1 240); do [ -z "$(squeue -h -j "$job" 2> /dev/null)" ] && break; sleep 0.5; done
[ -z "$(squeue -h -j "$job")" ] || fail "the array did not finish in 2 minutes: $(squeue)"
ls "$D"/slurm-"${job}"_*.out > /dev/null 2>&1 || fail "no task output files in $D"
"$DECM" sweep "$WORK/s.toml" --out "$D" --slurm > "$WORK/g.log" 2>&1 || fail "gather: $(cat "$WORK/g.log") $(cat "$D"/slurm-*.out)"
grep -q "gathering" "$WORK/g.log" || fail "no gathering: $(cat "$WORK/g.log")"
[ "$(grep -c ',stopped,3000,' "$D/sweep.csv")" -eq 4 ] || fail "sweep.csv: $(cat "$D/sweep.csv") $(cat "$D"/slurm-*.out)"
"$DECM" sweep "$WORK/s.toml" --out "$WORK/local" > /dev/null 2>&1 || fail "local sweep"
for m in $(cat "$D/members.txt"); do
  a=$(json_field "$D/$m/summary.json" state_hash)
  b=$(json_field "$WORK/local/$m/summary.json" state_hash)
  [ -n "$a" ] && [ "$a" = "$b" ] || fail "$m: hash $a from Slurm, $b locally"
done
# Slurm's warning before a time limit, sent by hand (USR1 to the batch shell): the task
# checkpoints, asks to be requeued, waits out Slurm's requeue delay (about 3 minutes),
# resumes and finishes with the hash of an uninterrupted run
cat > "$WORK/r.toml" <<TOML
preset = "table1-paper"
threads = 1
set = ["pack.rows=4", "pack.bottom_row=40", "backstop.step_m=0.002", "backstop.foot_radius_m=76", "output.checkpoint_every_s=0.5"]
[vary]
"material.mu" = [0.5]
TOML
R="$WORK/requeue"
"$DECM" sweep "$WORK/r.toml" --out "$R" --slurm --cpus 1 > "$WORK/r.log" 2>&1 || fail "--slurm: $(cat "$WORK/r.log")"
rjob=$(sed -n 's/^Submitted batch job \([0-9]*\).*/\1/p' "$WORK/r.log")
m=$(cat "$R/members.txt")
for _ in $(seq 1 60); do [ -f "$R/$m/snapshot.bin" ] && break; sleep 0.5; done
sleep 1
scancel --signal=USR1 --batch "${rjob}_0" || fail "scancel --signal=USR1"
for _ in $(seq 1 300); do [ -z "$(squeue -h -j "$rjob" 2> /dev/null)" ] && break; sleep 1; done
[ -z "$(squeue -h -j "$rjob")" ] || fail "the requeued task did not finish in 5 minutes: $(squeue)"
grep -q "resuming" "$R"/slurm-"${rjob}"_0.out || fail "the task did not resume: $(cat "$R"/slurm-*.out)"
"$DECM" sweep "$WORK/r.toml" --out "$WORK/rlocal" > /dev/null 2>&1 || fail "local run"
a=$(json_field "$R/$m/summary.json" state_hash)
b=$(json_field "$WORK/rlocal/$m/summary.json" state_hash)
[ -n "$a" ] && [ "$a" = "$b" ] || fail "requeued: hash $a, uninterrupted $b"
echo "slurm_cluster: job $job, 4 tasks on a real slurmd, gathered, hashes as a local sweep; job $rjob warned, requeued, resumed, the same hash"

