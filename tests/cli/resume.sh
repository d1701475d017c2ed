#!/usr/bin/env bash
# A run interrupted (cleanly, or killed with SIGKILL at an arbitrary moment) and resumed
# ends bitwise identical to one never interrupted: same state hash, same metrics.csv,
# stages.bin and faults.csv.
source "$(dirname "$0")/common.sh"
STEPS=6000
"$DECM" run table1-paper "${SMALL[@]}" --steps $STEPS --out "$WORK/straight" --quiet || fail "straight run"
want=$(json_field "$WORK/straight/summary.json" state_hash)
[ -n "$want" ] || fail "no state_hash in summary.json"
# stopped after 2000 steps, resumed to the end
"$DECM" run table1-paper "${SMALL[@]}" --steps 2000 --out "$WORK/split" --quiet || fail "first half"
"$DECM" run table1-paper "${SMALL[@]}" --steps $STEPS --out "$WORK/split" --resume --quiet || fail "resume"
got=$(json_field "$WORK/split/summary.json" state_hash)
[ "$got" = "$want" ] || fail "resumed hash $got != $want"
cmp -s "$WORK/straight/metrics.csv" "$WORK/split/metrics.csv" || fail "metrics.csv differs after resume"
cmp -s "$WORK/straight/stages.bin" "$WORK/split/stages.bin" || fail "stages.bin differs after resume"
cmp -s "$WORK/straight/faults.csv" "$WORK/split/faults.csv" || fail "faults.csv differs after resume"
echo "ok: stop and resume"
# killed with SIGKILL mid-run (snapshots every 0.05 s of wall time), resumed until done
"$DECM" run table1-paper "${SMALL[@]}" --set output.checkpoint_every_s=0.05 --steps $STEPS --out "$WORK/killed" --quiet &
pid=$!
# kill it once a snapshot exists (a loaded machine may take long to write the first),
# a little later still, so that it dies somewhere in the middle of a checkpoint interval
for _ in $(seq 600); do [ -e "$WORK/killed/snapshot.bin" ] && break; kill -0 $pid 2>/dev/null || break; sleep 0.1; done
sleep 0.3
kill -9 $pid 2>/dev/null
wait $pid 2>/dev/null
[ -e "$WORK/killed/snapshot.bin" ] || fail "no snapshot within 60 s"
"$DECM" run table1-paper "${SMALL[@]}" --set output.checkpoint_every_s=0.05 --steps $STEPS --out "$WORK/killed" --resume --quiet || fail "resume after kill"
got=$(json_field "$WORK/killed/summary.json" state_hash)
[ "$got" = "$want" ] || fail "hash after kill and resume $got != $want"
cmp -s "$WORK/straight/metrics.csv" "$WORK/killed/metrics.csv" || fail "metrics.csv differs after kill and resume"
cmp -s "$WORK/straight/faults.csv" "$WORK/killed/faults.csv" || fail "faults.csv differs after kill and resume"
echo "ok: killed and resumed"
# thread count does not change the result
"$DECM" run table1-paper "${SMALL[@]}" --steps $STEPS --threads 1 --out "$WORK/one" --quiet || fail "1 thread"
got=$(json_field "$WORK/one/summary.json" state_hash)
[ "$got" = "$want" ] || fail "1-thread hash $got != $want"
echo "resume: all passed"
