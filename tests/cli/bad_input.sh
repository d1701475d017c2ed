#!/usr/bin/env bash
# Bad input: one clear message naming file, line and key, exit code 2, nothing written.
source "$(dirname "$0")/common.sh"
expect() {  # expect NAME KEY_OR_TEXT TOML [extra args]
  local name=$1 want=$2 text=$3; shift 3
  printf '%b' "$text" > "$WORK/$name.toml"
  out=$("$DECM" run "$WORK/$name.toml" --out "$WORK/out-$name" "$@" 2>&1); code=$?
  [ $code -eq 2 ] || fail "$name: exit code $code, expected 2 ($out)"
  echo "$out" | grep -qF -- "$want" || fail "$name: message does not name '$want': $out"
  [ "$(echo "$out" | wc -l)" -le 2 ] || fail "$name: more than one message: $out"
  [ ! -e "$WORK/out-$name/metrics.csv" ] || fail "$name: wrote a result"
  echo "ok $name: $out"
}
expect syntax "$WORK/syntax.toml:2" '[pack]\nrows = = 3\n'
expect unknown_key "'pack.radius'" '[pack]\nradius = 38\n'
expect unknown_line "unknown_line.toml:3" '[pack]\nrows = 4\nradius = 38\n' 
expect wrong_type "'material.mu'" '[material]\nmu = "high"\n[backstop]\nstep_m = 0.01\n'
expect negative_friction "'base.mu'" '[base]\nmu = -0.2\n[backstop]\nstep_m = 0.01\n'
expect zero_radius "'pack.radius_m'" '[pack]\nradius_m = 0.0\n[backstop]\nstep_m = 0.01\n'
expect dt_too_large "'time.dt_over_period'" '[backstop]\nstep_m = 0.01\n[time]\ndt_over_period = 0.5\n'
expect does_not_fit "'pack.length_m'" '[pack]\nbottom_row = 100\nlength_m = 1000.0\n[backstop]\nstep_m = 0.01\n'
expect no_speed "'backstop.strain_per_step'" '[pack]\nrows = 3\n'
expect bad_integrator "'time.integrator'" '[backstop]\nstep_m = 0.01\n[time]\nintegrator = "rk4"\n'
expect bad_set "'base.mu'" '[backstop]\nstep_m = 0.01\n' --set base.mu=-3
expect unknown_set "'base.mew'" '[backstop]\nstep_m = 0.01\n' --set base.mew=1
# extends: only another preset file, found as the command line finds presets
expect extends_dot "'extends': '.' is a directory" 'extends = "."\n'
expect extends_empty "'extends': is empty" 'extends = ""\n'
expect extends_zero "'extends': '/dev/zero' is not a regular file" 'extends = "/dev/zero"\n'
expect extends_dir "is a directory" "extends = \"$WORK\"\n"
expect extends_missing "'extends': no preset file or preset named 'nosuch.toml'" 'extends = "nosuch.toml"\n'
expect extends_typo "did you mean 'table1-paper'?" 'extends = "tabel1-paper"\n'
printf 'extends = "cycle_b.toml"\n' > "$WORK/cycle_b.toml.in"; mv "$WORK/cycle_b.toml.in" "$WORK/cycle_b.toml"
sed -i 's/cycle_b/extends_cycle/' "$WORK/cycle_b.toml"
expect extends_cycle "cycle" 'extends = "cycle_b.toml"\n'
printf 'extends = "table1-paper"\n[pack]\nrows = 4\nbottom_row = 60\n' > "$WORK/by_name.toml"
out=$("$DECM" info "$WORK/by_name.toml" --config 2>&1) || fail "extends by name: $out"
echo "$out" | grep -q "dt_over_period = 0.0015915" || fail "extends by name does not take table1-paper's keys: $out"
echo "ok extends by name"
# --set values that are not TOML name the key
expect set_quote "'base.mu'" '[backstop]\nstep_m = 0.01\n' --set 'base.mu=a"b'
expect set_open_string "'time.integrator'" '[backstop]\nstep_m = 0.01\n' --set 'time.integrator="'
# the time step: too small for info as for run, and the printed bound is accepted
expect dt_tiny "'time.dt_over_period'" '[backstop]\nstep_m = 0.01\n[time]\ndt_over_period = 1e-308\n'
for p in table1 classroom-weak-base; do
  out=$("$DECM" info $p --set time.dt_over_period=1e-308 2>&1); code=$?
  [ $code -eq 2 ] && echo "$out" | grep -qF "'time.dt_over_period'" || fail "info $p, dt 1e-308: exit $code: $out"
done
out=$("$DECM" run table1 --set time.dt_over_period=0.5 --out "$WORK/dtbound" 2>&1)
bound=$(echo "$out" | sed -n 's/.*dt_over_period <= \([0-9.e+-]*\)).*/\1/p')
[ -n "$bound" ] || fail "no bound printed: $out"
"$DECM" info table1 --set time.dt_over_period="$bound" --config > /dev/null 2>&1 || fail "the printed bound $bound is refused"
echo "ok dt bound $bound accepted"
# a pack too small to be a wedge (two discs)
expect two_discs "'pack.rows'" '[pack]\nrows = 1\nbottom_row = 2\n[backstop]\nstep_m = 0.01\n'
out=$("$DECM" run table1 --set pack.rows=1 --set pack.bottom_row=2 --out "$WORK/two" 2>&1); code=$?
[ $code -eq 2 ] && echo "$out" | grep -qF "pack.bottom_row" || fail "two discs: exit $code: $out"
# the backstop's motion: a --set of one key replaces the preset's; two in a file are refused
out=$("$DECM" info table1 --set backstop.speed_m_s=50 --config 2>&1) || fail "--set backstop.speed_m_s on a step_m preset: $out"
echo "$out" | grep -q "^speed_m_s = 50" && echo "$out" | grep -q "^step_m = 0" || fail "speed_m_s did not replace step_m: $out"
expect two_speeds "exactly one of backstop.strain_per_step, backstop.step_m and backstop.speed_m_s" '[backstop]\nstep_m = 0.01\nspeed_m_s = 5.0\n'
echo "$out" > /dev/null
out=$("$DECM" run "$WORK/two_speeds.toml" --out "$WORK/ts" 2>&1)
echo "$out" | grep -qF "backstop.step_m (" && echo "$out" | grep -qF "two_speeds.toml:3" || fail "two speeds: names both keys: $out"
# typos: a preset name and a key get the nearest
out=$("$DECM" run tabel1 --out "$WORK/t" 2>&1); code=$?
[ $code -eq 2 ] && echo "$out" | grep -qF "did you mean 'table1'?" || fail "preset typo: $code $out"
expect key_typo "did you mean 'base.mu'?" '[backstop]\nstep_m = 0.01\n' --set base.muu=1
expect file_key_typo "did you mean 'material.mu'?" '[material]\nmuu = 0.3\n[backstop]\nstep_m = 0.01\n'
# info: --list without a preset, --keys from the schema
"$DECM" info --list | grep -qx table1 || fail "info --list"
keys=$("$DECM" info --keys) || fail "info --keys"
[ "$(echo "$keys" | wc -l)" -ge 45 ] || fail "info --keys: too few keys: $keys"
echo "$keys" | grep -E "^base.mu +number +- +>= 0 +0.5 +base friction" > /dev/null || fail "info --keys: base.mu: $keys"
echo "$keys" | grep -E "^output.metrics_every_m +number +m +> 0 " > /dev/null || fail "info --keys: unit: $keys"
echo "ok info --list and --keys"
# render, movie and figure: stages and convergences beyond the run, a movie not MP4, a column that is not there
"$DECM" run table1-paper "${SMALL[@]}" --steps 800 --out "$WORK/r" --quiet || fail "run for render"
for args in "render $WORK/r --at 50 --out $WORK/p|beyond the run: its 2 stages go from 0.000 to 0.040 km" \
            "render $WORK/r --stages 500:600 --out $WORK/p|starts beyond the run, which has stages 0 to 1" \
            "movie $WORK/r --stages 7 --out $WORK/m.mp4|starts beyond the run" \
            "figure fig5 $WORK/r --at 3 --out $WORK/f.png|beyond the run" \
            "movie $WORK/r --out $WORK/x.avi|give a name ending in .mp4" \
            "figure plot $WORK/r --y nosuchcol --out $WORK/c.png|has no column 'nosuchcol'; it has step, time_s"; do
  cmd=${args%%|*} want=${args#*|}
  # shellcheck disable=SC2086
  out=$("$DECM" $cmd 2>&1); code=$?
  [ $code -eq 2 ] && echo "$out" | grep -qF -- "$want" || fail "$cmd: exit $code, expected 2 with '$want': $out"
  echo "ok $cmd: $out"
done
[ ! -e "$WORK/p" ] && [ ! -e "$WORK/x.avi" ] && [ ! -e "$WORK/c.png" ] || fail "a refused command wrote output"
out=$("$DECM" run "$WORK/nonexistent.toml" --out "$WORK/x" 2>&1); code=$?
[ $code -eq 2 ] && echo "$out" | grep -q "no such preset" || fail "missing file: $code $out"
out=$("$DECM" run 2>&1); [ $? -eq 2 ] || fail "no arguments should be a usage error"
out=$("$DECM" run table1 --out "$WORK/y" --bogus 2>&1); [ $? -eq 2 ] && echo "$out" | grep -q -- "--bogus" || fail "unknown option: $out"
# an unknown option gets the nearest known one; every command has --help (exit 0)
out=$("$DECM" run table1 --otu "$WORK/y" 2>&1); code=$?
[ $code -eq 2 ] && echo "$out" | grep -qF -- "unknown option --otu (did you mean '--out'?)" || fail "option typo: $code $out"
out=$("$DECM" render "$WORK" --stage 3 --out "$WORK/p" 2>&1); code=$?
[ $code -eq 2 ] && echo "$out" | grep -qF -- "did you mean '--stages'" || fail "render option typo: $code $out"
for c in run info bench sweep validate accuracy render movie "figure fig4" "figure plot" view; do
  # shellcheck disable=SC2086
  out=$("$DECM" $c --help 2>&1) || fail "decm $c --help: exit $?"
  echo "$out" | grep -q "^Usage: decm $c" || fail "decm $c --help: no usage line: $out"
done
out=$("$DECM" rnu table1 2>&1); [ $? -eq 2 ] && echo "$out" | grep -qF "did you mean 'run'?" || fail "command typo: $out"
out=$("$DECM" figure fig44 "$WORK" 2>&1); [ $? -eq 2 ] && echo "$out" | grep -qF "did you mean 'fig4'?" || fail "figure typo: $out"
echo "ok: option typos and --help"
for args in "--repeat 3" "--repeat 0" "--kernel -1" "--kernel 5 --scale 0.5"; do
  # shellcheck disable=SC2086
  out=$("$DECM" bench table1-paper --steps 10 $args 2>&1); code=$?
  key=${args%% *}
  [ $code -eq 2 ] && echo "$out" | grep -q -- "'$key'" || fail "bench $args: exit $code, expected 2 naming $key: $out"
done
echo "bad input: all passed"
