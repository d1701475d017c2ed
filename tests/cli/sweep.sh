#!/usr/bin/env bash
# decm sweep: every combination runs, tied keys share a value, the table has one row per
# run, a second call skips what is finished, and a bad sweep file exits 2 naming the key.
source "$(dirname "$0")/common.sh"
cat > "$WORK/s.toml" <<TOML
preset = "table1"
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
before=$(stat -c %Y "$WORK/out/base.mu=0.2_material.mu=0.5/summary.json")
sleep 1
"$DECM" sweep "$WORK/s.toml" --out "$WORK/out" 2>/dev/null || fail "second sweep"
[ "$(stat -c %Y "$WORK/out/base.mu=0.2_material.mu=0.5/summary.json")" = "$before" ] || fail "a finished run was run again"
printf 'preset = "table1"\nvary = 3\nbogus = 1\n' > "$WORK/bad.toml"
out=$("$DECM" sweep "$WORK/bad.toml" --out "$WORK/bad" 2>&1); code=$?
[ $code -eq 2 ] && echo "$out" | grep -q "'bogus'" || fail "bad sweep: $code $out"
echo "sweep: all passed"
