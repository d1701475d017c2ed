#!/usr/bin/env python3
"""Table of the ramp study written by ramp_first_km.sh: per ramp, the mean +- standard
error over the members of the backstop force at 5 and 20 m of convergence, the deepest
contact, and height, ANS and surface slope at 1 km (the slope also averaged over the
rows from 500 m to 1 km, since one row's slope of a young pile is noisy)."""
import csv, glob, math, statistics as st, sys

out = sys.argv[1] if len(sys.argv) > 1 else "runs/ramp"
res = {}
for d in sorted(glob.glob(f"{out}/r*_s*")):
    ramp = d.rsplit("/", 1)[-1].split("_")[0][1:]
    rows = [x for x in csv.DictReader(open(d + "/metrics.csv")) if float(x["convergence_m"]) > 0]
    if not rows or abs(float(rows[-1]["convergence_m"]) - 1000) > 1:
        continue
    def at(c):
        return float(min(rows, key=lambda x: abs(float(x["convergence_m"]) - c))["backstop_force_N"])
    late = [float(x["surface_slope_deg"]) for x in rows if 500 <= float(x["convergence_m"]) <= 1000]
    last = rows[-1]
    res.setdefault(ramp, []).append((at(5.0), at(20.0), max(float(x["max_overlap_ratio"]) for x in rows),
                                     float(last["max_height_m"]), float(last["ans_m"]),
                                     float(last["surface_slope_deg"]), st.mean(late)))


def ms(a, d=3):
    se = st.stdev(a) / math.sqrt(len(a)) if len(a) > 1 else float("nan")
    return f"{st.mean(a):.{d}g} ± {se:.2g}"


print("| ramp | members | backstop force at 5 m [N] | at 20 m [N] | deepest contact [R] | height at 1 km [m] "
      "| ANS at 1 km [m] | slope at 1 km [°] | slope, 0.5–1 km mean [°] |")
print("|---|---|---|---|---|---|---|---|---|")
for k, v in sorted(res.items(), key=lambda kv: float(kv[0])):
    c = list(zip(*v))
    print(f"| {k} m | {len(v)} | {ms(c[0])} | {ms(c[1])} | {ms(c[2])} | {ms(c[3], 4)} | {ms(c[4])} "
          f"| {ms(c[5])} | {ms(c[6])} |")
