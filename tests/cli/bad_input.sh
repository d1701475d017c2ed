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
echo "ok: option typos and --help"
for args in "--repeat 3" "--repeat 0" "--kernel -1" "--kernel 5 --scale 0.5"; do
  # shellcheck disable=SC2086
  out=$("$DECM" bench table1-paper --steps 10 $args 2>&1); code=$?
  key=${args%% *}
  [ $code -eq 2 ] && echo "$out" | grep -q -- "'$key'" || fail "bench $args: exit $code, expected 2 naming $key: $out"
done
echo "bad input: all passed"
