#!/usr/bin/env python3
"""Fraction of elements at rest in a run's stages.bin: what sleeping the foreland could skip.

usage: rest_fraction.py RUN/stages.bin [RADIUS_m]

For each stage, an element counts as at rest when it moved less than eps (a fraction of
the radius) since the previous stage (one stage interval, 10,133 steps in Table 1) and
its speed at the stage is below 1e-3 of the backstop speed (the last two columns count
the displacement alone). A sleeping element's pairs
with other sleeping elements could be skipped; the script prints both the fraction of
elements and of element pairs (centres within 2.25 R, the contact list's reach) that
are at rest. Pure Python (Debian's python3, no numpy); the format is engine/stages.h.
"""
import math
import struct
import sys
from array import array


def main():
    path = sys.argv[1]
    R = float(sys.argv[2]) if len(sys.argv) > 2 else 38.0
    data = open(path, "rb").read()
    assert data[:8] == b"DECMSTG1", "not a stage file"
    version, n, meta_bytes = struct.unpack_from("<III", data, 8)
    off = 20 + meta_bytes + 16 * n + (8 if version >= 2 else 0)  # r, x0, y0 (f32), layer (i32), checksum
    magic, rb = struct.unpack_from("<II", data, off)
    nrec = (len(data) - off) // rb
    prev = None
    conv0 = None
    print("stage,step,convergence_m,shortening,rest_0.001R,rest_0.01R,rest_0.1R,pairs_rest_0.01R,moved_lt_0.01R,moved_lt_0.1R")
    for k in range(nrec):
        base = off + k * rb
        step, _t, conv, bx = struct.unpack_from("<qddd", data, base + 8)
        if conv0 is None:
            conv0 = bx + conv  # L0: backstop position plus convergence
        # x, y, theta, speed, force (f32 each) after the walls (and, from format 3, the foot)
        fields = base + 4 + 4 + 8 * 4 + 4 + 8 * 20 + (8 if version >= 3 else 0)
        x = array("f", data[fields:fields + 4 * n])
        y = array("f", data[fields + 4 * n:fields + 8 * n])
        speed = array("f", data[fields + 12 * n:fields + 16 * n])
        if prev is not None:
            px, py = prev
            vmax = 1e-3 * 53.45  # 1e-3 of Table 1's backstop speed [m/s]
            d = [math.hypot(x[e] - px[e], y[e] - py[e]) for e in range(n)]
            res = []
            for eps in (0.001, 0.01, 0.1):
                res.append(sum(1 for e in range(n) if d[e] < eps * R and speed[e] < vmax) / n)
            rest = [d[e] < 0.01 * R and speed[e] < vmax for e in range(n)]
            # displacement alone, whatever the speed (an upper bound on what could sleep)
            moved = [sum(1 for e in range(n) if d[e] < eps * R) / n for eps in (0.01, 0.1)]
            # pairs: cell grid of 2.25 R
            cell = 2.25 * R
            grid = {}
            for e in range(n):
                grid.setdefault((int(x[e] // cell), int(y[e] // cell)), []).append(e)
            pairs = both = 0
            for (cx, cy), es in grid.items():
                for ox in (-1, 0, 1):
                    for oy in (-1, 0, 1):
                        for b in grid.get((cx + ox, cy + oy), ()):
                            for a in es:
                                if a < b and (x[a] - x[b]) ** 2 + (y[a] - y[b]) ** 2 < cell * cell:
                                    pairs += 1
                                    both += rest[a] and rest[b]
            print(f"{k},{step},{conv:.1f},{conv / conv0:.3f},{res[0]:.4f},{res[1]:.4f},{res[2]:.4f},"
                  f"{both / max(pairs, 1):.4f},{moved[0]:.4f},{moved[1]:.4f}")
        prev = (x, y)


if __name__ == "__main__":
    main()
