#!/usr/bin/env bash
# decm validate --tiny: the report is written by the command with every claim, each with a
# verdict and finite numbers; a second call skips the finished runs; the wedge and fault
# columns of metrics.csv are used; a run whose
# metrics.csv lacks a column it needs fails naming the file and the column; bad options exit 2.
source "$(dirname "$0")/common.sh"
V=(validate --tiny --out "$WORK/v" --report "$WORK/V.md" --jobs 2)
"$DECM" "${V[@]}" 2>"$WORK/err" || fail "validate --tiny: $(tail -5 "$WORK/err")"
[ -s "$WORK/V.md" ] || fail "no report"
for c in C1 C2 C3 C4 C5 C6 C7 C8 C9 C10 C11 C12; do
  row=$(grep "^| $c |" "$WORK/V.md") || fail "claim $c missing from the report"
  echo "$row" | grep -Eq '\*\*(agrees|disagrees|not resolved|not measured)\*\*' || fail "claim $c has no verdict: $row"
done
# numbers finite: no nan or inf anywhere, and the claims that need no other engineer's
# columns measured (no n/a in their Measured cell)
grep -Eiw 'nan|-?inf' "$WORK/V.md" && fail "a number in the report is not finite"
for c in C1 C3 C4 C5 C6 C7 C9 C10; do
  cell=$(grep "^| $c |" "$WORK/V.md" | awk -F' \\| ' '{print $4}')
  [ -n "$cell" ] || fail "claim $c: empty measured cell"
  echo "$cell" | grep -q 'n/a' && fail "claim $c not measured: $cell"
done
grep -q "^| mue0.5-mub0.2-s1 | mub |" "$WORK/V.md" || fail "per-run table missing"
grep -q "Load average" "$WORK/V.md" || fail "no wall times and load"
grep -q "app/validate/claims\*.cpp" "$WORK/V.md" || fail "the report does not name where its claims live"
echo "ok: report written"
# a second call only measures: finished runs are not run again
before=$(stat -c %Y "$WORK/v/mue0.5-mub0.2-s1/summary.json")
sleep 1
"$DECM" "${V[@]}" 2>"$WORK/err2" || fail "second validate"
[ "$(stat -c %Y "$WORK/v/mue0.5-mub0.2-s1/summary.json")" = "$before" ] || fail "a finished run was run again"
grep -q starting "$WORK/err2" && fail "second call started runs: $(cat "$WORK/err2")"
echo "ok: finished runs skipped"
# the engine's own wedge columns are what the report reads: the mode and the friction
# split (C11 measured from basal_friction_J / internal_friction_J)
grep -q "from the \`mode\` column" "$WORK/V.md" || fail "the mode column was not used"
grep "^| C11 |" "$WORK/V.md" | grep -q 'not measured' && fail "C11 not measured: $(grep '^| C11 |' "$WORK/V.md")"
echo "ok: wedge columns read by name"
# a metrics.csv without the ANS column: the command fails and names file and column
sed -i '1s/,ans_m,/,ans_renamed,/' "$WORK/v/mue0.5-mub0.8-s2/metrics.csv"
out=$("$DECM" "${V[@]}" 2>&1); code=$?
[ $code -eq 1 ] && echo "$out" | grep -q "mue0.5-mub0.8-s2/metrics.csv: no column 'ans_m'" || fail "missing column: $code $out"
out=$("$DECM" validate --tiny --full 2>&1); code=$?
[ $code -eq 2 ] || fail "--tiny --full should exit 2: $code $out"
out=$("$DECM" validate --tiny --seeds 0 2>&1); code=$?
[ $code -eq 2 ] || fail "--seeds 0 should exit 2: $code $out"
echo "validate: all passed"
