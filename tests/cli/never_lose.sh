#!/usr/bin/env bash
# Never lose a run: an --out that holds a run is refused unless --resume or --force; a
# finished run resumed keeps every row and stage (also without its summary.json, as a
# kill after the last snapshot leaves it); a resume that would lose rows is refused; a
# run ends by saying what it wrote; SIGTERM and SIGINT checkpoint and print the command
# that resumes; summary.json and config.toml name the program that wrote them.
source "$(dirname "$0")/common.sh"
snap() { for f in metrics.csv faults.csv stages.bin summary.json; do cp "$1/$f" "$1.$f.before" 2>/dev/null; done; }
same() {  # same DIR WHAT: the files kept in snap are unchanged
  for f in metrics.csv faults.csv stages.bin; do
    cmp -s "$1/$f" "$1.$f.before" || fail "$2: $f changed"
  done
}

# 1. a second run into the same directory is refused, naming it, --resume and --force
"$DECM" run table1-paper "${SMALL[@]}" --steps 1234 --out "$WORK/a" --quiet || fail "first run"
snap "$WORK/a"
out=$("$DECM" run table1-paper "${SMALL[@]}" --steps 10 --out "$WORK/a" 2>&1); code=$?
[ $code -eq 2 ] || fail "run into a run directory: exit $code, expected 2: $out"
for w in "$WORK/a" --resume --force; do echo "$out" | grep -qF -- "$w" || fail "refusal does not name $w: $out"; done
same "$WORK/a" "refused run"
cmp -s "$WORK/a/summary.json" "$WORK/a.summary.json.before" || fail "refused run: summary.json changed"
echo "ok: a run directory is not overwritten: $out"
"$DECM" run table1-paper "${SMALL[@]}" --steps 10 --out "$WORK/a" --resume --force > /dev/null 2>&1
[ $? -eq 2 ] || fail "--resume with --force should be a usage error"

# 2. resuming a run that stopped at --steps 1234 (not on the metrics interval of 400
# steps nor the stage interval of 800) with the same --steps keeps its last row and stage
"$DECM" run table1-paper "${SMALL[@]}" --steps 1234 --out "$WORK/a" --resume --quiet || fail "resume of a stopped run"
same "$WORK/a" "resume at the same --steps"
[ "$(tail -1 "$WORK/a/metrics.csv" | cut -d, -f1)" = 1234 ] || fail "metrics.csv lost the row at step 1234"
echo "ok: a stopped run resumed where it stopped keeps its last row and stage"

# 3. a finished run (9120 steps, not on either interval) resumed: nothing lost, also when
# summary.json is missing (killed between the last snapshot and the summary)
FIN=("${SMALL[@]}" --set backstop.shortening=0.1)
"$DECM" run table1-paper "${FIN[@]}" --out "$WORK/done" --quiet || fail "finished run"
[ "$(json_field "$WORK/done/summary.json" status)" = done ] || fail "status done"
hash=$(json_field "$WORK/done/summary.json" state_hash)
snap "$WORK/done"
"$DECM" run table1-paper "${FIN[@]}" --out "$WORK/done" --resume --quiet || fail "resume of a finished run"
same "$WORK/done" "resume of a finished run"
rm "$WORK/done/summary.json"
"$DECM" run table1-paper "${FIN[@]}" --out "$WORK/done" --resume --quiet || fail "resume without summary.json"
same "$WORK/done" "resume of a finished run without summary.json"
[ "$(json_field "$WORK/done/summary.json" status)" = done ] || fail "summary.json not written again as done"
[ "$(json_field "$WORK/done/summary.json" state_hash)" = "$hash" ] || fail "state hash changed"
echo "ok: a finished run resumed keeps every row and stage, with or without summary.json"

# 4. a resume that would lose rows is refused (exit 2, naming the file), changing nothing
for f in metrics.csv stages.bin faults.csv; do
  cp -r "$WORK/a" "$WORK/lost-$f"
  rm "$WORK/lost-$f/$f"
  out=$("$DECM" run table1-paper "${SMALL[@]}" --steps 2000 --out "$WORK/lost-$f" --resume 2>&1); code=$?
  [ $code -eq 2 ] && echo "$out" | grep -qF "$f" || fail "resume without $f: exit $code: $out"
  [ ! -e "$WORK/lost-$f/$f" ] || fail "resume without $f wrote it"
  echo "ok: resume without $f refused: $out"
done
cp -r "$WORK/a" "$WORK/short"
head -3 "$WORK/a/metrics.csv" > "$WORK/short/metrics.csv"  # rows up to step 400 of 1200
out=$("$DECM" run table1-paper "${SMALL[@]}" --steps 2000 --out "$WORK/short" --resume 2>&1); code=$?
[ $code -eq 2 ] && echo "$out" | grep -qF "ends at step 400" || fail "resume with rows missing: exit $code: $out"
cp -r "$WORK/a" "$WORK/nosnap"
rm "$WORK/nosnap/snapshot.bin"
out=$("$DECM" run table1-paper "${SMALL[@]}" --steps 2000 --out "$WORK/nosnap" --resume 2>&1); code=$?
[ $code -eq 2 ] && echo "$out" | grep -qF -- "--force" || fail "resume without a snapshot over results: exit $code: $out"
echo "ok: resumes that would lose rows are refused"

# 5. the end of a run says what it wrote and where the wedge is
out=$("$DECM" run table1-paper "${SMALL[@]}" --steps 800 --out "$WORK/b" 2>&1) || fail "run b: $out"
for w in "metrics.csv" "stages.bin" "snapshot.bin" "summary.json" "config.toml" "max height" "ANS" "surface slope" "mode"; do
  echo "$out" | grep -qF "$w" || fail "end of run report lacks '$w': $out"
done
echo "$out" | grep -E "metrics.csv +[0-9.]+ (B|kB)" | grep -q "3 rows" || fail "report: metrics.csv size and rows: $out"
echo "ok: the end of a run lists what it wrote"

# 6. summary.json and config.toml name the program
for k in program_version program_commit build_type; do
  [ -n "$(json_field "$WORK/b/summary.json" $k)" ] || fail "summary.json lacks $k"
done
head -1 "$WORK/b/config.toml" | grep -q "^# written by decm [0-9]" || fail "config.toml does not name the program: $(head -1 "$WORK/b/config.toml")"
echo "ok: summary.json and config.toml carry the version: $(head -1 "$WORK/b/config.toml")"

# 7. SIGTERM (and SIGINT) checkpoint, exit 130 and print the command that resumes; that
# command ends as an uninterrupted run does
STEPS=(--steps 4000 --set output.checkpoint_every_s=1000)
"$DECM" run classroom-weak-base "${STEPS[@]}" --out "$WORK/straight" --quiet || fail "straight run"
want=$(json_field "$WORK/straight/summary.json" state_hash)
for sig in TERM INT; do
  "$DECM" run classroom-weak-base "${STEPS[@]}" --out "$WORK/sig$sig" --quiet 2> "$WORK/sig$sig.err" &
  pid=$!
  for _ in $(seq 300); do [ -s "$WORK/sig$sig/metrics.csv" ] && [ "$(wc -l < "$WORK/sig$sig/metrics.csv")" -ge 2 ] && break; sleep 0.05; done
  kill -$sig $pid
  wait $pid; code=$?
  [ $code -eq 130 ] || fail "SIG$sig: exit $code, expected 130: $(cat "$WORK/sig$sig.err")"
  cmd=$(grep -A1 "continue with" "$WORK/sig$sig.err" | tail -1)
  echo "$cmd" | grep -qF -- "--resume" && echo "$cmd" | grep -qF -- "--out $WORK/sig$sig" ||
    fail "SIG$sig: no resume command: $(cat "$WORK/sig$sig.err")"
  eval "$cmd" > /dev/null 2>&1 || fail "SIG$sig: the printed command failed: $cmd"
  [ "$(json_field "$WORK/sig$sig/summary.json" state_hash)" = "$want" ] || fail "SIG$sig: resumed hash differs"
  cmp -s "$WORK/straight/metrics.csv" "$WORK/sig$sig/metrics.csv" || fail "SIG$sig: metrics.csv differs"
  echo "ok: SIG$sig checkpoints and prints: $cmd"
done
echo "never lose: all passed"
