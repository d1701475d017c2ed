#!/usr/bin/env python3
"""The paper's series as the presets run them: one row per run of a `decm sweep` over
presets (presets/sweeps/mueE-mub.toml), with its speed, steps, final ANS and slope, the
mode-2 fraction and how quasi-static it was; a CSV on stdout, or a Markdown table with
--markdown.

    python3 docs/bench/series_table.py runs/mue0.2 runs/mue0.5 runs/mue0.8 > series.csv
"""
import csv
import json
import os
import sys

TABLE1_SPEED = 53.4495  # Table 1's backstop speed at its own time step [m/s]


def mode2_fraction(metrics):
    modes = [int(r["mode"]) for r in csv.DictReader(open(metrics)) if r.get("mode") in ("1", "2")]
    return sum(m == 2 for m in modes) / len(modes) if modes else float("nan")


def rows(sweep_dirs):
    for d in sweep_dirs:
        for run in sorted(os.listdir(d)):
            s_path = os.path.join(d, run, "summary.json")
            if not os.path.exists(s_path):
                continue
            s = json.load(open(s_path))
            yield {
                "preset": run.split("=", 1)[-1],
                "status": s["status"],
                "speed_m_s": round(s["backstop_speed_m_s"], 3),
                "speed_x": round(s["backstop_speed_m_s"] / TABLE1_SPEED, 3),
                "foot_m": s.get("backstop_foot_radius_m", ""),
                "steps": s["steps"],
                "convergence_m": round(s["convergence_m"], 1),
                "ans_m": round(s["ans_m"], 1),
                "surface_slope_deg": round(s["surface_slope_deg"], 2),
                "mode2_fraction": round(mode2_fraction(os.path.join(d, run, "metrics.csv")), 3),
                "ke_ratio_median": s.get("ke_ratio_median"),
                "ke_ratio_max": s.get("ke_ratio_max"),
                "inertial_number_median": s.get("inertial_number_median"),
                "wall_s": round(s["wall_s"], 1),
            }


def main(argv):
    markdown = "--markdown" in argv
    dirs = [a for a in argv if a != "--markdown"]
    out = list(rows(dirs))
    if not out:
        sys.exit("no runs with a summary.json under " + " ".join(dirs))
    if markdown:
        cols = ["preset", "speed_x", "steps", "ans_m", "surface_slope_deg", "mode2_fraction", "ke_ratio_median",
                "inertial_number_median"]
        print("| " + " | ".join(cols) + " |")
        print("|" + "---|" * len(cols))
        for r in out:
            print("| " + " | ".join(f"{r[c]:.4g}" if isinstance(r[c], float) else str(r[c]) for c in cols) + " |")
    else:
        w = csv.DictWriter(sys.stdout, fieldnames=list(out[0].keys()))
        w.writeheader()
        w.writerows(out)


if __name__ == "__main__":
    main(sys.argv[1:])
