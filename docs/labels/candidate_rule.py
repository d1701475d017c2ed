"""A candidate mode rule against the labels by eye, tuned on them (README.md, "A candidate").

    python3 docs/labels/candidate_rule.py RUNS_DIR [LABELS.csv]

Per labelled stage: the column uplift of the engine's rule (elements rising more than
R/4 over the measure interval, 2R columns, the same area threshold), smoothed over h0;
its peak's distance behind the toe (metrics.csv's toe_x_m) and from the backstop, in h0.
Mode 1 when the peak is within f1 h0 behind the toe and not within f2 h0 of the
backstop, mode 2 the other way round, else 0; a table for a grid of f1 and f2.
"""
import csv, os, sys
import numpy as np
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'tools'))
import decm_stages
runs = sys.argv[1] if len(sys.argv) > 1 else 'runs/validate-full'
labels_file = sys.argv[2] if len(sys.argv) > 2 else 'modes.csv'
labels = list(csv.DictReader(open(os.path.join(os.path.dirname(os.path.abspath(__file__)), labels_file))))
R = 38.0
cache = {}; mcache = {}
feat = []
for row in labels:
    run, k = row['run'], int(row['stage'])
    st = cache.setdefault(run, decm_stages.StageFile(f'{runs}/{run}/stages.bin'))
    rows = mcache.setdefault(run, list(csv.DictReader(open(f'{runs}/{run}/metrics.csv'))))
    now, then = st[k], st[k - 2]
    m = min(rows, key=lambda r: abs(float(r['convergence_m']) - now['convergence_m']))
    toe, h0, bx = float(m['toe_x_m']), float(m['h0_m']), now['backstop_x_m']
    D = now['convergence_m'] - then['convergence_m']
    x = now['x'].astype(float); u = (now['y'] - then['y']).astype(float); r = st.r.astype(float)
    col = 2 * R; x_lo = min(0.0, x.min()); ncol = int(np.ceil((max(bx, x_lo + col) - x_lo) / col))
    c = np.clip(((x - x_lo) / col).astype(int), 0, ncol - 1)
    a = np.pi * r * r
    sa = np.bincount(c, a, ncol); sau = np.bincount(c, a * np.where(u > 0.25 * R, u, 0), ncol)
    U = np.where(sa > 0, sau / np.maximum(sa, 1e-300), 0)
    A = (U * col).sum(); xs = x_lo + (np.arange(ncol) + 0.5) * col
    w = max(1, int(round(h0 / col)))
    Us = np.convolve(U, np.ones(w) / w, mode='same')
    xp = xs[int(np.argmax(Us))]
    feat.append((row['label'], (xp - toe) / h0, (bx - xp) / h0, A >= 0.25 * h0 * D))
for f1 in (1, 1.5, 2, 2.5, 3):
    for f2 in (1, 2, 3):
        t = {l: {1: 0, 2: 0, 0: 0} for l in ('1', '2', 'm', '0')}
        for lab, behind_toe, from_back, ok in feat:
            front, rear = behind_toe < f1, from_back < f2
            mode = 0 if not ok else (1 if front and not rear else 2 if rear and not front else 0)
            t[lab][mode] += 1
        good = t['1'][1] + t['2'][2]; wrong = t['1'][2] + t['2'][1]
        print(f"front < {f1} h0 behind the toe, rear < {f2} h0 of the backstop: labelled 1: {t['1']}, 2: {t['2']}, m: {t['m']}; right {good}/{sum(t['1'].values()) + sum(t['2'].values())}, other mode {wrong}")
