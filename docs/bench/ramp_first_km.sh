#!/bin/bash
# The start-up ramp's effect on the first kilometre of table1 (docs/PERFORMANCE.md,
# "Backstop speed"): twelve perturbed packs with no ramp and with the default 2R ramp
# (on the sharp corner, so that only the ramp differs from the run before it had one),
# then the table. Run from the repository root:  bash docs/bench/ramp_first_km.sh [runs/ramp]
set -e
out=${1:-runs/ramp}
decm=${DECM:-build/decm}
step=$(python3 -c "import tomllib;print(tomllib.load(open('presets/table1.toml','rb'))['backstop']['step_m'])")
for ramp in 0 76; do for seed in $(seq 1 12); do
  dir=$out/r${ramp}_s${seed}
  [ -f $dir/summary.json ] && continue
  steps=$(python3 -c "import math;print(math.ceil((1000+$ramp)/$step))")
  $decm run table1 --out $dir --force --threads 1 --steps $steps --quiet --set backstop.foot_radius_m=0 \
    --set backstop.ramp_m=$ramp --set pack.perturbation=0.001 --set pack.seed=$seed \
    --set output.metrics_every_m=5 --set output.stage_every_m=250 > /dev/null
done; done
python3 docs/bench/ramp_first_km.py $out
