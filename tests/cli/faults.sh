#!/usr/bin/env bash
# faults.csv and the fault columns of metrics.csv on the classroom wedge's first 720 m:
# the counts per row are the segments listed for that step, kinds and dips are in range,
# and a run stopped half-way and resumed writes the same faults.csv.
source "$(dirname "$0")/common.sh"
STEPS=6000  # 720 m of convergence at 0.12 m per step
"$DECM" run classroom-weak-base --steps $STEPS --out "$WORK/straight" --quiet || fail "run"
F="$WORK/straight/faults.csv"
[ "$(head -1 "$F")" = "step,convergence_m,kind,x_m,y_m,length_m,dip_deg,shift_m" ] || fail "faults.csv header"
lines=$(($(wc -l < "$F") - 1))
[ $lines -gt 0 ] || fail "no fault segment in 720 m of convergence"
# kinds and dips
awk -F, 'NR > 1 && !($3 == "pro" || $3 == "retro" || $3 == "normal") { exit 1 }' "$F" || fail "bad kind"
awk -F, 'NR > 1 && ($7 < 10 || $7 > 80 || $6 <= 0) { exit 1 }' "$F" || fail "dip outside 10-80 deg or no length"
# metrics.csv counts = segments in faults.csv at that step
awk -F, 'FNR == 1 { for (c = 1; c <= NF; ++c) col[$c] = c; next }
  FILENAME ~ /faults/ { n[$1 "," $3]++; next }
  { s = $1; if ($col["pro_thrusts"] != n[s ",pro"] + 0 || $col["retro_thrusts"] != n[s ",retro"] + 0 ||
        $col["normal_faults"] != n[s ",normal"] + 0 || $col["faults"] != n[s ",pro"] + n[s ",retro"] + n[s ",normal"])
      { print "step " s; bad = 1 } }
  END { exit bad }' "$F" "$WORK/straight/metrics.csv" || fail "metrics.csv counts differ from faults.csv"
echo "ok: $lines segments, counts agree with metrics.csv"
"$DECM" run classroom-weak-base --steps 3000 --out "$WORK/split" --quiet || fail "first half"
"$DECM" run classroom-weak-base --steps $STEPS --out "$WORK/split" --resume --quiet || fail "resume"
cmp -s "$F" "$WORK/split/faults.csv" || fail "faults.csv differs after resume"
cmp -s "$WORK/straight/metrics.csv" "$WORK/split/metrics.csv" || fail "metrics.csv differs after resume"
echo "faults: all passed"
