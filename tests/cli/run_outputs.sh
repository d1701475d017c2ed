#!/usr/bin/env bash
# `decm run --steps 0` settles, writes its metrics row and stops; outputs are complete;
# an unstable run stops with exit code 3, a message, its last good snapshot, and no NaN.
source "$(dirname "$0")/common.sh"
"$DECM" run table1-paper "${SMALL[@]}" --steps 0 --out "$WORK/s0" --quiet || fail "settle only"
[ "$(wc -l < "$WORK/s0/metrics.csv")" -eq 2 ] || fail "settle-only metrics.csv should have a header and one row"
head -1 "$WORK/s0/metrics.csv" | grep -q "step,time_s,convergence_m,max_height_m,ans_m,surface_slope_deg" || fail "header"
head -1 "$WORK/s0/metrics.csv" | grep -q "faults,pro_thrusts,retro_thrusts,normal_faults,pro_dip_deg,retro_dip_deg" || fail "fault columns"
[ "$(cat "$WORK/s0/faults.csv")" = "step,convergence_m,kind,x_m,y_m,length_m,dip_deg,shift_m" ] || fail "faults.csv: a header and no segment before compression"
for k in elements steps convergence_m wall_s state_hash; do
  [ -n "$(json_field "$WORK/s0/summary.json" $k)" ] || fail "summary.json lacks $k"
done
[ "$(json_field "$WORK/s0/summary.json" elements)" = 238 ] || fail "4 layers of 60 and 59 discs are 238 elements"
[ -s "$WORK/s0/config.toml" ] && [ -s "$WORK/s0/snapshot.bin" ] && [ -s "$WORK/s0/stages.bin" ] || fail "missing outputs"
"$DECM" run "$WORK/s0/config.toml" --steps 0 --out "$WORK/s0b" --quiet || fail "config.toml is itself a preset"
echo "ok: settle only"
out=$("$DECM" run table1-paper "${SMALL[@]}" --set backstop.step_m=2 --out "$WORK/bad" 2>&1); code=$?
[ $code -eq 3 ] || fail "unstable run: exit $code, expected 3: $out"
echo "$out" | grep -q "unstable" || fail "no message: $out"
grep -qi "nan" "$WORK/bad/metrics.csv" && fail "NaN in metrics.csv"
[ "$(json_field "$WORK/bad/summary.json" status)" = unstable ] || fail "summary status"
# summary.json is JSON (the unstable run's message included): NaN as null, strings escaped
python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); assert j["status"]=="unstable" and j["message"]' "$WORK/bad/summary.json" ||
  fail "summary.json of the unstable run is not valid JSON"
echo "ok: unstable -> exit 3: $(echo "$out" | grep unstable | head -1)"
"$DECM" info table1-paper | grep -q "^elements *8993" || fail "info"
# (table1's rounded foot takes the disc of the bottom row in the corner)
"$DECM" info table1 | grep -q "^elements *8992" || fail "info: table1 with its foot"
"$DECM" bench table1-paper "${SMALL[@]}" --steps 200 --threads 1 --json | grep -q '"element_steps_per_s"' || fail "bench --json"
# the per-phase profile and, with --scale, one line per pack size, the bytes per element and a CSV
b=$("$DECM" bench table1-paper "${SMALL[@]}" --steps 50 --threads 1 --json)
for k in neighbour_s pairs_s walls_s integrate_s diagnostics_s state_bytes_per_element; do
  echo "$b" | grep -q "\"$k\"" || fail "bench --json: no $k"
done
# --probe: on two threads the time a cache line takes between the first two cores, a
# positive number of ns (null for one thread, or with one CPU to run on; null without --probe)
b=$("$DECM" bench table1-paper "${SMALL[@]}" --steps 20 --threads 1,2 --json)
echo "$b" | grep '"threads":2,' | grep -q '"core_to_core_ns":null' || fail "bench --json: core_to_core_ns without --probe: $b"
b=$("$DECM" bench table1-paper "${SMALL[@]}" --steps 20 --threads 1,2 --probe --json)
echo "$b" | grep '"threads":1,' | grep -q '"core_to_core_ns":null' || fail "bench --json: core_to_core_ns for one thread: $b"
if [ "$(nproc)" -ge 2 ]; then
  ns=$(echo "$b" | grep '"threads":2,' | grep -v '"bench"' | sed 's/.*"core_to_core_ns":\([^,]*\),.*/\1/')
  awk -v n="$ns" 'BEGIN { exit !(n > 0 && n < 1e6) }' || fail "bench --json: core_to_core_ns for two threads: $ns"
fi
# --probe: copies of the pack in one process (one per CPU, at least two), each alone and
# then all at once
probe="$b"
copies=$(( $(nproc) < 2 ? 2 : $(nproc) ))
[ "$(echo "$b" | grep -c '"bench":"copies"')" = "$copies" ] || fail "bench --probe: $copies copy lines: $b"
for r in $(echo "$b" | grep '"bench":"copies"' | sed 's/.*"element_steps_per_s":\([0-9.]*\),"alone_element_steps_per_s":\([0-9.]*\).*/\1 \2/'); do
  awk -v r="$r" 'BEGIN { exit !(r > 0) }' || fail "bench --probe: a copy's rate of $r: $b"
done
for k in elements threads steps element_steps_per_s; do
  [ "$(echo "$b" | grep -c "\"$k\":")" = "$(echo "$b" | wc -l)" ] || fail "bench --probe --json: a line without $k: $b"
done
# --probe: the page-sharing probe (app/bench_probe.h), one line with the keys of every bench line
if [ "$(nproc)" -ge 2 ]; then
  b=$(echo "$probe" | grep '"bench":"pages"')
  [ "$(echo "$b" | wc -l)" = 1 ] || fail "bench --probe: one pages line: $b"
  for k in elements threads steps element_steps_per_s own_pages_element_steps_per_s shared_pages_us own_pages_us; do
    echo "$b" | grep -q "\"$k\":" || fail "bench --probe --json: no $k: $b"
  done
  r=$(echo "$b" | sed 's/.*"element_steps_per_s":\([0-9.]*\),.*/\1/')
  awk -v r="$r" 'BEGIN { exit !(r > 0) }' || fail "bench --probe: a pages rate of $r: $b"
fi
# --kernel: the pair kernel alone, per path, on 1 thread and on 2 in shared arrays and in copies
b=$("$DECM" bench table1-paper "${SMALL[@]}" --steps 20 --threads 1,2 --kernel 5 --json)
for want in '1 shared' '2 shared' '2 per-thread copies'; do
  t=${want%% *} arrays=${want#* }
  echo "$b" | grep "\"threads\":$t," | grep -qF "\"kernel\":\"generic\",\"arrays\":\"$arrays\"" ||
    fail "bench --kernel: no generic line on $t thread(s) with $arrays arrays: $b"
done
echo "$b" | grep '"threads":2,' | grep -F '"kernel":"generic","arrays":"shared"' | grep -Eq '"ns_per_pair":\[[0-9.]+,[0-9.]+\]' ||
  fail "bench --kernel: two threads' ns per pair"
for k in elements threads steps element_steps_per_s; do  # the keys every bench line has
  [ "$(echo "$b" | grep -c "\"$k\":")" = "$(echo "$b" | wc -l)" ] || fail "bench --kernel --json: a line without $k: $b"
done
b=$("$DECM" bench table1-paper --set pack.rows=4 --scale 0.25,0.5 --budget 1e5 --threads 1 --json --csv "$WORK/scaling.csv")
[ "$(echo "$b" | grep -c '"scale"')" = 2 ] || fail "bench --scale: two sizes"
echo "$b" | grep -q '"peak_rss_bytes_per_element"' || fail "bench --scale: peak RSS"
[ "$(grep -vc '^#' "$WORK/scaling.csv")" = 3 ] || fail "bench --csv: header and two rows"
echo "run outputs: all passed"
