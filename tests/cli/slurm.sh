#!/usr/bin/env bash
# decm sweep on a cluster: --task N runs member N alone (as an array task does), --slurm
# --no-submit writes DIR/sweep.sbatch for the unfinished members, the script run as
# Slurm would run each task (SLURM_ARRAY_TASK_ID set; its #SBATCH lines are comments to
# bash) finishes them, USR1 (Slurm's warning before the time limit) makes a task
# checkpoint and ask to be requeued, the requeued task resumes, and --slurm with every
# member finished gathers sweep.csv without submitting. Without a Slurm daemon, in
# seconds: the requeue is recorded by a stand-in `scontrol` on PATH (slurm_cluster.sh
# does it all on a real Slurm).
source "$(dirname "$0")/common.sh"
cat > "$WORK/s.toml" <<TOML
preset = "table1-paper"
threads = 1
set = ["pack.rows=4", "pack.bottom_row=40", "backstop.step_m=0.005", "backstop.foot_radius_m=76", "output.checkpoint_every_s=0.5"]
[vary]
"base.mu,left.mu,backstop.mu" = [0.2, 1.0]
"material.mu" = [0.5, 0.8]
TOML
D="$WORK/out"
# --task: one member, by the numbering in members.txt
"$DECM" sweep "$WORK/s.toml" --out "$D" --task 1 2>/dev/null || fail "--task 1"
[ "$(wc -l < "$D/members.txt")" -eq 4 ] || fail "members.txt: $(cat "$D/members.txt")"
m1=$(sed -n 2p "$D/members.txt")
grep -q '"status": "done"' "$D/$m1/summary.json" || fail "member 1 did not run"
[ "$(ls -d "$D"/*/ | wc -l)" -eq 1 ] || fail "--task 1 ran more than one member: $(ls "$D")"
out=$("$DECM" sweep "$WORK/s.toml" --out "$D" --task 4 2>&1); [ $? -eq 2 ] && echo "$out" | grep -q "members 0 to 3" ||
  fail "--task out of range: $out"
# --slurm --no-submit: the array for the three members left
"$DECM" sweep "$WORK/s.toml" --out "$D" --slurm --cpus 1 --time 0:10:00 --partition debug --no-submit > "$WORK/log" ||
  fail "--slurm --no-submit: $(cat "$WORK/log")"
S="$D/sweep.sbatch"
bash -n "$S" || fail "the script is not valid bash"
grep -q '^#SBATCH --array=0-2$' "$S" || fail "array: $(grep array "$S")"
grep -q '^#SBATCH --time=0:10:00$' "$S" && grep -q '^#SBATCH --partition=debug$' "$S" &&
  grep -q '^#SBATCH --signal=B:USR1@120$' "$S" && grep -q '^#SBATCH --requeue$' "$S" || fail "sbatch options: $(grep SBATCH "$S")"
# a stand-in scontrol that records the requeue it is asked for
mkdir -p "$WORK/bin"
printf '#!/bin/sh\necho "$@" >> "%s/requeued"\n' "$WORK" > "$WORK/bin/scontrol"
chmod +x "$WORK/bin/scontrol"
# task 0 warned before its time limit: checkpoints (exit 130) and is requeued
PATH="$WORK/bin:$PATH" SLURM_ARRAY_JOB_ID=7 SLURM_ARRAY_TASK_ID=0 bash "$S" > "$WORK/t0.log" 2>&1 &
bpid=$!
m0=$(sed -n 1p "$D/members.txt")
for _ in $(seq 1 100); do [ -f "$D/$m0/snapshot.bin" ] && break; sleep 0.1; done
sleep 0.5
kill -USR1 $bpid
wait $bpid; code=$?
[ $code -eq 130 ] || fail "a warned task should exit 130 after its checkpoint, got $code: $(cat "$WORK/t0.log")"
grep -q "^requeue 7_0$" "$WORK/requeued" || fail "no requeue asked: $(cat "$WORK/requeued" 2>/dev/null)"
grep -q '"status": "interrupted"' "$D/$m0/summary.json" || fail "member 0 not interrupted: $(cat "$D/$m0/summary.json")"
# the requeued task and the other two
for i in 0 1 2; do
  PATH="$WORK/bin:$PATH" SLURM_ARRAY_JOB_ID=7 SLURM_ARRAY_TASK_ID=$i bash "$S" > "$WORK/t$i.log" 2>&1 ||
    fail "task $i: $(tail -3 "$WORK/t$i.log")"
done
grep -q "resuming" "$WORK/t0.log" || fail "the requeued task did not resume: $(cat "$WORK/t0.log")"
# every member finished: --slurm gathers (and calls no sbatch: none is on PATH here)
"$DECM" sweep "$WORK/s.toml" --out "$D" --slurm > "$WORK/g.log" 2>&1 || fail "gather: $(cat "$WORK/g.log")"
grep -q "gathering" "$WORK/g.log" || fail "no gathering: $(cat "$WORK/g.log")"
[ "$(grep -c ',done,' "$D/sweep.csv")" -eq 4 ] || fail "sweep.csv: $(cat "$D/sweep.csv")"
# the same members, the same results as one local sweep would give (resume is bitwise)
"$DECM" sweep "$WORK/s.toml" --out "$WORK/local" > /dev/null 2>&1 || fail "local sweep"
for m in $(cat "$D/members.txt"); do
  a=$(json_field "$D/$m/summary.json" state_hash)
  b=$(json_field "$WORK/local/$m/summary.json" state_hash)
  [ -n "$a" ] && [ "$a" = "$b" ] || fail "$m: hash $a on the array, $b locally"
done
out=$("$DECM" sweep "$WORK/s.toml" --out "$D" --time 1:00 2>&1); [ $? -eq 2 ] || fail "--time without --slurm: $out"
echo "slurm: all passed (the array run by hand)"
