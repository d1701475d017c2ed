#!/usr/bin/env bash
# decm accuracy: a setting identical to the reference gives members bitwise equal to the
# reference members, so its error is exactly the reference members' RMS deviation, which
# is the spread / sqrt((N+1)/(N-1)) (sqrt(3) for N = 2), its bias (its mean against the
# reference's mean) is zero, one member's standard deviation is the spread * sqrt(N/(N+1)),
# and the bias that chaos alone leaves, sqrt(sd^2/N + sd^2/N), is that sd; the two-disc impact with Verlet
# at Table 1's dt rebounds within 0.2 % of the spring-dashpot's exact restitution; the
# time step is a fraction of each integrator's own limit (engine/config.h,
# stability_limit_s), so Table 1's dt = 0.01 sqrt(m/k) = 3.36766e-4 s is 0.25 of the paper
# scheme's 4 zeta sqrt(m/k) and 0.0261206 of Verlet's; bad study files exit 2 naming the key.
source "$(dirname "$0")/common.sh"
cat > "$WORK/s.toml" <<TOML
preset = "table1-paper"
set = ["pack.rows=4", "pack.bottom_row=40", "backstop.shortening=0.1", "output.stage_every_m=40", "output.metrics_every_m=20"]
jobs = 2
threads = 1
perturbation = 0.01
seeds = [1, 2]
impact_dt_over_limit = [0.0261206, 0.25]
[reference]
integrator = "paper"
dt_factor = 1.0
speed_factor = 3.0
[[setting]]
integrator = "paper"
dt_factor = 1.0
speed_factor = 3.0
against = "reference"
[[setting]]
integrator = "verlet"
dt_factor = 20.0
speed_factor = 3.0
TOML
"$DECM" accuracy "$WORK/s.toml" --out "$WORK/out" 2>/dev/null || fail "accuracy"
csv="$WORK/out/speed_error.csv"
[ "$(wc -l < "$csv")" -eq 4 ] || fail "speed_error.csv should have a header and 3 rows: $(cat "$csv")"
[ -s "$WORK/out/speed_error.png" ] || fail "no speed_error.png"
col() { head -1 "$csv" | tr ',' '\n' | grep -nx "$1" | cut -d: -f1; }
same=$(grep "^paper_dtx1_v3," "$csv") || fail "no row for the setting equal to the reference: $(cat "$csv")"
for m in height ans profile; do
  e=$(echo "$same" | cut -d, -f"$(col ${m}_err)")
  s=$(echo "$same" | cut -d, -f"$(col ${m}_spread)")
  awk -v e="$e" -v s="$s" 'BEGIN { exit !(s > 0 && (e * sqrt(3) / s - 1)^2 < 1e-8) }' ||
    fail "$m: error $e should be the spread $s / sqrt(3)"
done
for m in height ans profile; do  # (the pack is too small for a wedge slope)
  s=$(echo "$same" | cut -d, -f"$(col ${m}_spread)")
  b=$(echo "$same" | cut -d, -f"$(col ${m}_bias)")
  sd=$(echo "$same" | cut -d, -f"$(col ${m}_sd)")
  nz=$(echo "$same" | cut -d, -f"$(col ${m}_bias_noise)")
  awk -v b="$b" -v s="$s" -v sd="$sd" -v nz="$nz" 'BEGIN { exit !(b == 0 && s > 0 && (sd / (s * sqrt(2 / 3)) - 1)^2 < 1e-8 && (nz / sd - 1)^2 < 1e-8) }' ||
    fail "$m: bias $b should be 0, sd $sd the spread $s * sqrt(2/3), noise $nz the sd"
done
[ "$(echo "$same" | cut -d, -f"$(col within_spread)")" = yes ] || fail "the reference setting itself is not within the spread"
# against a named setting (here the reference itself): the same zero bias, within, not resolved
for m in height ans profile mode2; do
  b=$(echo "$same" | cut -d, -f"$(col against_${m}_bias)")
  awk -v b="$b" 'BEGIN { exit !(b == 0) }' || fail "against: $m bias $b should be 0"
done
[ "$(echo "$same" | cut -d, -f"$(col against_within)")" = yes ] && [ "$(echo "$same" | cut -d, -f"$(col against_resolved)")" = no ] ||
  fail "against the reference itself: $(echo "$same" | cut -d, -f"$(col against_within)"),$(echo "$same" | cut -d, -f"$(col against_resolved)")"
verlet=$(grep "^verlet_dtx20_v3," "$csv") || fail "no verlet row"
e=$(echo "$verlet" | cut -d, -f"$(col height_err)")
awk -v e="$e" 'BEGIN { exit !(e > 0) }' || fail "a different setting should differ: $e"
b=$(echo "$verlet" | cut -d, -f"$(col height_bias)")
awk -v b="$b" 'BEGIN { exit !(b > 0) }' || fail "a different setting should have a bias: $b"
ic="$WORK/out/contact_error.csv"
[ "$(wc -l < "$ic")" -eq 5 ] || fail "contact_error.csv: $(cat "$ic")"
# the same dt for both at their own fraction of their own limit
for row in "verlet,0.0261206," "paper,0.25,"; do
  dt=$(grep "^$row" "$ic" | cut -d, -f3)
  awk -v d="$dt" 'BEGIN { exit !((d / 3.36766e-4 - 1)^2 < 1e-10) }' || fail "$row dt $dt, not Table 1's 3.36766e-4 s"
done
for row in "reference,paper,0.25," "verlet_dtx20_v3,verlet,0.52241,"; do
  grep -q "^$row" "$csv" || fail "no row $row in speed_error.csv: $(cut -d, -f1-4 "$csv")"
done
r=$(grep "^verlet,0.0261206," "$ic" | cut -d, -f7)
awk -v r="$r" 'BEGIN { exit !(r * r < 0.002 * 0.002) }' || fail "verlet restitution error $r above 0.2 %"
r=$(grep "^paper,0.25," "$ic" | cut -d, -f7)
awk -v r="$r" 'BEGIN { exit !(r > 0.005 && r < 0.02) }' || fail "the paper's scheme should heat the rebound by about 1 %: $r"
# the chart again from the CSV alone, as for a study whose runs are gone
png=$("$DECM" accuracy "$WORK/s.toml" --out "$WORK/replot" --plot "$csv") || fail "--plot failed"
[ "$png" = "$WORK/replot/speed_error.png" ] && [ -s "$png" ] || fail "--plot wrote no chart: $png"
cmp -s "$png" "$WORK/out/speed_error.png" || fail "--plot drew another chart than the study did"
out=$("$DECM" accuracy "$WORK/s.toml" --out "$WORK/replot" --plot "$WORK/none.csv" 2>&1); code=$?
[ $code -ne 0 ] && echo "$out" | grep -q "none.csv" || fail "--plot of a missing file: $code $out"
printf 'preset = "table1"\nbogus = 1\n[reference]\ndt_factor = 1.0\n' > "$WORK/bad.toml"
out=$("$DECM" accuracy "$WORK/bad.toml" --out "$WORK/bad" 2>&1); code=$?
[ $code -eq 2 ] && echo "$out" | grep -q "'bogus'" || fail "bad study: $code $out"
printf 'preset = "table1"\n[reference]\ndt_over_limit = 2.0\n' > "$WORK/bad2.toml"
out=$("$DECM" accuracy "$WORK/bad2.toml" --out "$WORK/bad" 2>&1); code=$?
[ $code -eq 2 ] && echo "$out" | grep -q "reference.dt_over_limit" || fail "dt above the limit: $code $out"
printf 'preset = "table1"\n[reference]\ndt_factor = 1.0\n[[setting]]\ndt_factor = 1.0\nagainst = "nosuch"\n' > "$WORK/bad3.toml"
out=$("$DECM" accuracy "$WORK/bad3.toml" --out "$WORK/bad" 2>&1); code=$?
[ $code -eq 2 ] && echo "$out" | grep -q "setting.against" && echo "$out" | grep -q "nosuch" || fail "against an unknown setting: $code $out"
echo "accuracy: all passed"
