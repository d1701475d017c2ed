#!/usr/bin/env bash
# decm sweep: every combination runs, tied keys share a value, the table has one row per
# run, a second call skips what is finished, and a bad sweep file exits 2 naming the key.
source "$(dirname "$0")/common.sh"
cat > "$WORK/s.toml" <<TOML
preset = "table1-paper"
jobs = 2
threads = 1
steps = 1000
set = ["pack.rows=4", "pack.bottom_row=40", "backstop.step_m=0.05"]
[vary]
"base.mu,left.mu,backstop.mu" = [0.2, 1.0]
"material.mu" = [0.5, 0.8]
TOML
"$DECM" sweep "$WORK/s.toml" --out "$WORK/out" 2>/dev/null || fail "sweep"
[ "$(wc -l < "$WORK/out/sweep.csv")" -eq 5 ] || fail "sweep.csv should have a header and 4 rows: $(cat "$WORK/out/sweep.csv")"
head -1 "$WORK/out/sweep.csv" | grep -q "^run,base.mu,material.mu,status" || fail "header: $(head -1 "$WORK/out/sweep.csv")"
grep -A3 "^\[base\]" "$WORK/out/base.mu=1_material.mu=0.8/config.toml" | grep -q "mu = 1.0" || fail "base.mu not applied"
grep -A3 "^\[left\]" "$WORK/out/base.mu=1_material.mu=0.8/config.toml" | grep -q "mu = 1.0" || fail "left.mu not tied to base.mu"
[ "$(grep -c ',stopped,1000,' "$WORK/out/sweep.csv")" -eq 4 ] || fail "every run should stop at 1000 steps"
# the wedge columns: the values of each run's last metrics.csv row (h0 is the pack's
# height, 4 rows of R = 38 m: 2R + 3 R sqrt(3) = 273.5 m), mode2_fraction a fraction
# or empty when no row has a mode (these runs stop before the wedge is large enough)
awk -F, 'NR == 1 { for (c = 1; c <= NF; ++c) col[$c] = c; n = NF; next }
  { if (NF != n) { print "row " NR ": " NF " fields, header " n; bad = 1 }
    h0 = $col["h0_m"]; f = $col["mode2_fraction"]; m = $col["mode"]
    if (h0 !~ /^[0-9.]+$/ || h0 < 273 || h0 > 274) { print "h0_m " h0; bad = 1 }
    if (f != "" && (f !~ /^[0-9.]+$/ || f < 0 || f > 1)) { print "mode2_fraction " f; bad = 1 }
    if (m !~ /^[012]$/) { print "mode " m; bad = 1 }
    if ($col["basal_friction_J"] !~ /^[0-9.]+e[+-][0-9]+$/ || $col["basal_friction_J"] <= 0) { print "basal work"; bad = 1 }
    if ($col["faults"] !~ /^[0-9]+$/) { print "faults " $col["faults"]; bad = 1 } }
  END { exit bad }' "$WORK/out/sweep.csv" || fail "wedge columns: $(cat "$WORK/out/sweep.csv")"
# how quasi-static each run was, the last columns, as its summary.json has them
head -1 "$WORK/out/sweep.csv" | grep -q ",mode2_fraction,ke_ratio_median,ke_ratio_max,inertial_number_median$" ||
  fail "quasi-static columns: $(head -1 "$WORK/out/sweep.csv")"
# ... copied from the last row of that run's metrics.csv
run=base.mu=1_material.mu=0.8
for c in h0_m h1_m x_w_m mode normal_faults internal_friction_J mub_crit_eq12 mub_crit_eq19; do
  want=$(awk -F, -v c=$c 'NR == 1 { for (k = 1; k <= NF; ++k) if ($k == c) i = k; next } { v = $i } END { print v }' \
    "$WORK/out/$run/metrics.csv")
  got=$(awk -F, -v c=$c -v r=$run 'NR == 1 { for (k = 1; k <= NF; ++k) if ($k == c) i = k; next } $1 == r { print $i }' \
    "$WORK/out/sweep.csv")
  [ "$got" = "$want" ] || fail "$c: sweep.csv '$got', metrics.csv '$want'"
done
# of the rows with a mode (1 or 2), those in mode 2
want=$(awk -F, 'NR == 1 { for (k = 1; k <= NF; ++k) if ($k == "mode") i = k; next } $i == 1 || $i == 2 { n++; t += ($i == 2) }
  END { if (n > 0) printf "%.4f", t / n }' "$WORK/out/$run/metrics.csv")
got=$(awk -F, -v r=$run 'NR == 1 { for (k = 1; k <= NF; ++k) if ($k == "mode2_fraction") i = k; next } $1 == r { print $i }' \
  "$WORK/out/sweep.csv")
[ "$got" = "$want" ] || fail "mode2_fraction: sweep.csv '$got', from metrics.csv '$want'"
before=$(stat -c %Y "$WORK/out/base.mu=0.2_material.mu=0.5/summary.json")
sleep 1
"$DECM" sweep "$WORK/s.toml" --out "$WORK/out" 2>/dev/null || fail "second sweep"
[ "$(stat -c %Y "$WORK/out/base.mu=0.2_material.mu=0.5/summary.json")" = "$before" ] || fail "a finished run was run again"
# SIGTERM to the sweep: its runs (child processes) checkpoint, the sweep exits 130, and the
# next call resumes them to the end
cat > "$WORK/long.toml" <<TOML
preset = "table1-paper"
jobs = 2
threads = 1
set = ["pack.rows=8", "pack.bottom_row=120", "output.checkpoint_every_s=0.2"]
[vary]
"base.mu,left.mu" = [0.3, 0.6]
TOML
"$DECM" sweep "$WORK/long.toml" --out "$WORK/long" 2>/dev/null & pid=$!
for _ in $(seq 1 100); do  # until both runs have written a checkpoint
  n=$(ls "$WORK"/long/*/snapshot.bin 2>/dev/null | wc -l)
  [ "$n" -ge 2 ] && break
  sleep 0.1
done
sleep 0.5
kill -TERM $pid
wait $pid; code=$?
[ $code -eq 130 ] || fail "sweep after SIGTERM: exit $code, expected 130"
for d in "$WORK"/long/*/; do
  grep -q '"status": "interrupted"' "$d/summary.json" || fail "$d after SIGTERM: $(cat "$d/summary.json" 2>&1 | head -5)"
  [ -f "$d/snapshot.bin" ] || fail "$d: no checkpoint"
done
# resumed, and stopped 2000 steps beyond the further of the two
n=$(cat "$WORK"/long/*/summary.json | sed -n 's/.*"steps": \([0-9]*\).*/\1/p' | sort -n | tail -1)
n=$((n + 2000))
sed -i "s/^jobs = 2\$/jobs = 2\nsteps = $n/" "$WORK/long.toml"
"$DECM" sweep "$WORK/long.toml" --out "$WORK/long" 2>"$WORK/long.err" || fail "resumed sweep: $(cat "$WORK/long.err")"
[ "$(grep -c resuming "$WORK/long.err")" -eq 2 ] || fail "both runs should resume: $(cat "$WORK/long.err")"
[ "$(grep -c ",stopped,$n," "$WORK/long/sweep.csv")" -eq 2 ] || fail "resumed runs should reach $n steps: $(cat "$WORK/long/sweep.csv")"
printf 'preset = "table1"\nvary = 3\nbogus = 1\n' > "$WORK/bad.toml"
out=$("$DECM" sweep "$WORK/bad.toml" --out "$WORK/bad" 2>&1); code=$?
[ $code -eq 2 ] && echo "$out" | grep -q "'bogus'" || fail "bad sweep: $code $out"
# [vary] preset: whole presets in place of the base one, each named by its file's stem
# (the [vary] entries come in the order of their keys)
cat > "$WORK/p.toml" <<TOML
jobs = 2
steps = 300
set = ["pack.rows=4", "pack.bottom_row=40"]
[vary]
preset = ["classroom-weak-base", "classroom-strong-base"]
"material.mu" = [0.5]
TOML
"$DECM" sweep "$WORK/p.toml" --out "$WORK/pout" 2>/dev/null || fail "sweep over presets"
head -1 "$WORK/pout/sweep.csv" | grep -q "^run,material.mu,preset,status" || fail "preset sweep header: $(head -1 "$WORK/pout/sweep.csv")"
grep -A3 "^\[base\]" "$WORK/pout/material.mu=0.5_preset=classroom-strong-base/config.toml" | grep -q "mu = 1.0" \
  || fail "the strong-base member does not run its own preset"
grep -A3 "^\[base\]" "$WORK/pout/material.mu=0.5_preset=classroom-weak-base/config.toml" | grep -q "mu = 0.2" \
  || fail "the weak-base member does not run its own preset"
printf 'preset = "table1"\n[vary]\npreset = ["table1"]\n' > "$WORK/both.toml"
"$DECM" sweep "$WORK/both.toml" --out "$WORK/bout" 2> "$WORK/both.err"; rc=$?
[ $rc -eq 2 ] && grep -q "not both" "$WORK/both.err" || fail "a base preset and [vary] preset: exit $rc, $(cat "$WORK/both.err")"
echo "sweep: all passed"
