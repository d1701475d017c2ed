"""How the mode-2 fraction's crossing of 1/2 moves when each threshold of the engine's
mode rule (engine/wedge.h, growth_mode) moves.

    python3 docs/labels/threshold_sweep.py RUNS_DIR

RUNS_DIR holds `decm validate --full --seeds 4` runs (mue0.5-mubB-sS). The rule is
evaluated again from the stage files over the measure interval (two stages, 364.8 m;
the engine evaluates it at every metrics row, so the fractions here, over every second
stage, are close to but not the report's), with one threshold at a time moved from the
engine's value: the uplift area below which the mode is undetermined (0.25 h0 D), the
distance behind the toe within which the uplift's centre makes it frontal (h0), and how
near the backstop 90 % of the uplift must reach for underthrusting (h0). Prints, per
setting, the mode-2 fraction per mu_b (mean over packs) and the crossing's mean ± SE.
"""
import csv
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import decm_stages  # noqa: E402

R = 38.0
MUBS = ["0.2", "0.3", "0.4", "0.5", "0.6", "0.8", "1", "1.5"]


def features(runs_dir, run):
    """Per stage pair: area / (h0 D), uplift centre behind the toe / h0, backstop - x90 / h0."""
    st = decm_stages.StageFile(os.path.join(runs_dir, run, "stages.bin"))
    rows = list(csv.DictReader(open(os.path.join(runs_dir, run, "metrics.csv"))))
    conv = np.array([float(r["convergence_m"]) for r in rows])
    out = []
    for k in range(2, len(st), 2):
        now, then = st[k], st[k - 2]
        m = rows[int(np.argmin(np.abs(conv - now["convergence_m"])))]
        toe, h0, bx = float(m["toe_x_m"]), float(m["h0_m"]), now["backstop_x_m"]
        D = now["convergence_m"] - then["convergence_m"]
        if D <= 0 or h0 <= 0:
            continue
        x = now["x"].astype(float)
        u = (now["y"] - then["y"]).astype(float)
        r = st.r.astype(float)
        col = 2 * R
        x_lo = min(0.0, x.min())
        ncol = int(np.ceil((max(bx, x_lo + col) - x_lo) / col))
        c = np.clip(((x - x_lo) / col).astype(int), 0, ncol - 1)
        a = np.pi * r * r
        sa = np.bincount(c, a, ncol)
        sau = np.bincount(c, a * np.where(u > 0.25 * R, u, 0), ncol)
        U = np.where(sa > 0, sau / np.maximum(sa, 1e-300), 0)
        A = (U * col).sum()
        if A <= 0:
            out.append((0.0, np.inf, np.inf))
            continue
        xs = x_lo + (np.arange(ncol) + 0.5) * col
        ux = (U * col * xs).sum() / A
        cum = np.cumsum(U * col)
        x90 = xs[min(len(xs) - 1, int(np.searchsorted(cum, 0.9 * A)))]
        out.append((A / (h0 * D), (ux - toe) / h0, (bx - x90) / h0))
    return np.array(out)


def fraction(f, area, front, rear):
    ok = f[:, 0] >= area
    m1 = ok & (f[:, 1] < front)
    m2 = ok & ~m1 & (f[:, 2] <= rear)
    decided = m1.sum() + m2.sum()
    return m2.sum() / decided if decided else np.nan


def crossing(fracs):
    b = [float(x) for x in MUBS]
    for i in range(1, len(b)):
        if fracs[i - 1] < 0.5 <= fracs[i]:
            return b[i - 1] + (0.5 - fracs[i - 1]) / (fracs[i] - fracs[i - 1]) * (b[i] - b[i - 1])
    return np.nan


def main(argv):
    if len(argv) != 2:
        print(__doc__)
        return 2
    feats = {(b, s): features(argv[1], f"mue0.5-mub{b}-s{s}") for b in MUBS for s in range(1, 5)}
    settings = [("engine", 0.25, 1.0, 1.0)]
    settings += [(f"area {a}", a, 1.0, 1.0) for a in (0.1, 0.5)]
    settings += [(f"front {f} h0", 0.25, f, 1.0) for f in (0.5, 2.0, 3.0)]
    settings += [(f"rear {r} h0", 0.25, 1.0, r) for r in (0.5, 2.0)]
    print("| setting | mode-2 fraction per mu_b " + " ".join(MUBS) + " | crossing |")
    print("|---|---|---|")
    for name, area, front, rear in settings:
        per = np.array([[fraction(feats[(b, s)], area, front, rear) for b in MUBS] for s in range(1, 5)])
        cs = np.array([crossing(p) for p in per])
        cs = cs[np.isfinite(cs)]
        se = cs.std(ddof=1) / np.sqrt(len(cs)) if len(cs) > 1 else np.nan
        fr = " ".join(f"{v:.2f}" for v in np.nanmean(per, axis=0))
        print(f"| {name} | {fr} | {cs.mean():.2f} ± {se:.2f} ({len(cs)}) |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
