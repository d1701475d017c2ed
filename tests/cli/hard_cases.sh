#!/usr/bin/env bash
# The hard cases of docs/PERFORMANCE.md ("Hard cases") on small scenes: each run either
# finishes with a bounded error or stops with exit code 3 and a message naming the cause;
# a time step above the integrator's limit is refused with exit 2 naming the key. No run
# may write NaN or inf to metrics.csv, summary.json or stages.bin.
source "$(dirname "$0")/common.sh"
# 6 layers of 100 and 99 discs (597 elements), one thread
S=(--threads 1 --quiet --set pack.rows=6 --set pack.bottom_row=100 --set output.metrics_every_m=20
  --set output.stage_every_m=40)
# the classroom's integrator and time step, its backstop step (0.12 m)
C=(--set time.integrator=verlet --set time.dt_over_period=0.01 --set backstop.step_m=0.12)
# the integrators' limits as dt_over_period (engine/config.h): Verlet (2 / omega_max)
# (sqrt(1 + z^2) - z) with omega_max^2 = 24 k/m, z = 0.064; paper 4 zeta sqrt(m/k)
VL=0.0609310926
PL=0.0063661977

# metrics.csv columns: 11 backstop_work_J, 14 energy_residual_J, 15 base_force_N,
# 16 weight_N, 18 max_overlap_ratio
last() { tail -n 1 "$1/metrics.csv" | cut -d, -f"$2"; }
first() { sed -n 2p "$1/metrics.csv" | cut -d, -f"$2"; }
residual_over_work() { awk -F, 'NR > 1 { r = $14; w = $11 } END { print (w > 0 ? (r < 0 ? -r : r) / w : 1e9) }' "$1/metrics.csv"; }
max_overlap() { awk -F, 'NR > 1 && $18 > m { m = $18 } END { print m + 0 }' "$1/metrics.csv"; }
below() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a < b) }'; }

# case NAME EXIT PATTERN ARGS...: runs `decm run ARGS`, checks the exit code, the
# message (exit 2 and 3) and that no output holds a non-finite number
case_() {
  local name=$1 want=$2 pattern=$3
  shift 3
  local out code
  out=$("$DECM" run "$@" --out "$WORK/$name" 2>&1)
  code=$?
  [ "$code" -eq "$want" ] || fail "$name: exit $code, expected $want: $out"
  if [ "$want" -ne 0 ]; then echo "$out" | grep -q -- "$pattern" || fail "$name: no '$pattern' in: $out"; fi
  if [ "$want" -ne 2 ]; then
    grep -qiE 'nan|inf' "$WORK/$name/metrics.csv" && fail "$name: non-finite value in metrics.csv"
    # (null is JSON's "no value": allowed only for the theory's critical frictions,
    # which have none for some wedge shapes, and the quasi-static statistics of a run
    # shorter than h0 of convergence; anything else null came from a NaN)
    grep -vE '"message"|"mub_crit_eq(12|19)": null|"(ke_ratio|fluct_ke_ratio|inertial_number)_(median|max)": null' \
      "$WORK/$name/summary.json" | grep -qiE 'nan|inf|null' &&
      fail "$name: non-finite value in summary.json"
    # (a run that stops while settling has written no stage)
    if [ -f "$WORK/$name/stages.bin" ]; then
      "$DECM" info "$WORK/$name/stages.bin" > /dev/null || fail "$name: non-finite value in stages.bin"
    fi
  fi
  echo "ok: $name -> exit $code${pattern:+ ($(echo "$out" | grep -o -- "$pattern" | head -n 1))}"
}

# Fig. 18's strong material (mu_e = 10, mu_b = 0.8): finishes, energy closes to 2 %
case_ mue10 0 "" fig18-mue10-mub0.8 "${S[@]}" "${C[@]}" --steps 3000
r=$(residual_over_work "$WORK/mue10") && below "$r" 0.02 || fail "mue10: energy residual $r of the backstop work"
o=$(max_overlap "$WORK/mue10") && below "$o" 0.3 || fail "mue10: overlap $o R"

# mu_b = 100 on every wall with the paper's sharp corner: a strut of elements from the
# backstop to the base locks (mu_base mu_backstop >= 1, docs/PHYSICS.md "The corner") and
# the backstop crushes the corner; the message points to the rounded foot
case_ mub100 3 "jammed in the corner" mue0.5-mub100 "${S[@]}" "${C[@]}" --set backstop.foot_radius_m=0 --steps 3000
echo "$(cat "$WORK/mub100/summary.json")" | grep -q "foot_radius_m" || fail "mub100: the message does not name backstop.foot_radius_m"

# frictionless base: the settled base force is the weight (no wall friction to hold any)
case_ mub0 0 "" table1-paper "${S[@]}" "${C[@]}" --set base.mu=0 --set left.mu=0 --steps 3000
b=$(awk -v f="$(first "$WORK/mub0" 15)" -v w="$(first "$WORK/mub0" 16)" 'BEGIN { d = f / w - 1; print d < 0 ? -d : d }')
below "$b" 0.01 || fail "mub0: settled base force differs from the weight by $b of it"
r=$(residual_over_work "$WORK/mub0") && below "$r" 0.02 || fail "mub0: energy residual $r of the backstop work"

# a backstop 10 and 100 times the preset's step: it strikes faster than the pack responds
case_ fast10 3 "strikes faster" table1-paper "${S[@]}" --set backstop.step_m=0.18 --steps 3000
case_ fast100 3 "strikes faster" table1-paper "${S[@]}" --set backstop.step_m=1.8 --steps 3000

# time steps against the integrators' limits: below, bounded; above, refused
for f in 0.5 0.95; do
  case_ "verlet$f" 0 "" table1-paper "${S[@]}" --set time.integrator=verlet --set backstop.step_m=0.5 --steps 2000 \
    --set time.dt_over_period="$(awk -v f=$f -v l=$VL 'BEGIN { print f * l }')"
  r=$(residual_over_work "$WORK/verlet$f") && below "$r" 0.15 || fail "verlet $f: energy residual $r of the work"
done
case_ verlet1.2 2 "'time.dt_over_period'" table1-paper "${S[@]}" --set time.integrator=verlet \
  --set time.dt_over_period="$(awk -v l=$VL 'BEGIN { print 1.2 * l }')"
for f in 0.5 1.0; do
  case_ "paper$f" 0 "" table1-paper "${S[@]}" --set backstop.step_m=0.05 --steps 3000 \
    --set time.dt_over_period="$(awk -v f=$f -v l=$PL 'BEGIN { print f * l * 0.9999 }')"
  r=$(residual_over_work "$WORK/paper$f") && below "$r" 0.05 || fail "paper $f: energy residual $r of the work"
done
case_ paper1.2 2 "'time.dt_over_period'" table1-paper "${S[@]}" \
  --set time.dt_over_period="$(awk -v l=$PL 'BEGIN { print 1.2 * l }')"

# a deep pile (40 layers) of soft elements: the settled overlap at the bottom is the
# column's weight over kn, 40 m g / kn = 4.45 m = 0.117 R for kn = 1e9 N/m (a little
# less: the walls' friction carries some of it); at 1e8 N/m it would be 1.2 R
# (the backstop at 0.02 m per step, 0.026 of the soft pack's response speed)
D=(--threads 1 --quiet --set pack.rows=40 --set pack.bottom_row=30 --set output.metrics_every_m=20
  --set output.stage_every_m=40 --set backstop.step_m=0.02)
case_ deep 0 "" table1-paper "${D[@]}" --set material.kn_N_m=1e9 --set material.ks_N_m=1e9 --steps 1000
o=$(first "$WORK/deep" 18)
below 0.09 "$o" && below "$o" 0.14 || fail "deep pile: settled overlap $o R, expected about 0.117 R"
case_ deep_soft 3 "while settling" table1-paper "${D[@]}" --set material.kn_N_m=1e8 --set material.ks_N_m=1e8
# the corner crush: the classroom's strong base (mu 1.0) with a backstop of mu 1.0 instead
# of 0.5 presses the corner element 0.9 R into the base within about 0.5 km
case_ corner 3 "jammed in the corner" classroom-strong-base --threads 1 --quiet --set backstop.mu=1.0 --steps 8000
echo "hard cases: all passed"
