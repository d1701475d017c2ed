"""Read DECM stage files (DIR/stages.bin, written by `decm run`) with numpy.

The layout is documented in engine/stages.h and docs/OUTPUTS.md ("File formats"); this
reader follows it for formats 1 to 3 and checks the xxh3 checksums only if the
`xxhash` module is there (Debian: python3-xxhash).

    import decm_stages
    st = decm_stages.StageFile("runs/table1/stages.bin")
    st.header["title"], st.n, len(st)          # metadata, elements, stages
    s = st[-1]                                  # the last stage: a dict of numpy arrays
    s["x"], s["y"], s["vx"], s["convergence_m"], s["walls"]

Per stage: step, time_s, convergence_m, backstop_x_m, walls (a list of (kind, x0, y0,
x1, y1)), foot_radius_m and foot_x_m (0 before format 3), and per element x, y, theta,
speed, force, and vx, vy (None before format 3). The header's per-element r, x0, y0 and
layer are in st.r, st.x0, st.y0, st.layer. Run as a script it prints a summary:
`python3 tools/decm_stages.py RUN_DIR/stages.bin`.
"""
import json
import struct
import sys

import numpy as np

MAGIC = b"DECMSTG1"
RECORD_MAGIC = 0x45475453  # "STGE"
MAX_WALLS = 8
WALL_KINDS = ("base", "left", "backstop", "upper wall", "top plate", "fixed")


class StageFile:
    def __init__(self, path):
        self.path = path
        with open(path, "rb") as f:
            self._b = f.read()
        b = self._b
        if b[:8] != MAGIC:
            raise ValueError(f"{path}: not a DECM stage file")
        self.version, self.n, meta_bytes = struct.unpack_from("<III", b, 8)
        if not 1 <= self.version <= 3:
            raise ValueError(f"{path}: stage file format {self.version}, this reader reads 1 to 3")
        k = 20
        self.header = json.loads(b[k:k + meta_bytes].decode())
        k += meta_bytes
        n = self.n
        self.r = np.frombuffer(b, "<f4", n, k)
        self.x0 = np.frombuffer(b, "<f4", n, k + 4 * n)
        self.y0 = np.frombuffer(b, "<f4", n, k + 8 * n)
        self.layer = np.frombuffer(b, "<i4", n, k + 12 * n)
        k += 16 * n
        if self.version >= 2:
            self._check(0, k, struct.unpack_from("<Q", b, k)[0], "header")
            k += 8
        self._data = k
        fields = 7 if self.version >= 3 else 5
        self.record_bytes = (4 + 4 + 8 * 4 + 4 + MAX_WALLS * 20 + (8 if self.version >= 3 else 0) + 4 * fields * n +
                             (8 if self.version >= 2 else 0))
        self._count = (len(b) - k) // self.record_bytes

    def _check(self, start, end, want, what):
        try:
            import xxhash
        except ImportError:
            return
        if xxhash.xxh3_64_intdigest(self._b[start:end]) != want:
            raise ValueError(f"{self.path}: {what} is damaged (checksum)")

    def __len__(self):
        return self._count

    def __getitem__(self, k):
        if k < 0:
            k += self._count
        if not 0 <= k < self._count:
            raise IndexError(k)
        b, n = self._b, self.n
        at = self._data + k * self.record_bytes
        magic, size = struct.unpack_from("<II", b, at)
        if magic != RECORD_MAGIC or size != self.record_bytes:
            raise ValueError(f"{self.path}: record {k} is damaged (no record starts there)")
        if self.version >= 2:
            end = at + self.record_bytes - 8
            self._check(at, end, struct.unpack_from("<Q", b, end)[0], f"record {k}")
        step, time_s, conv, bx = struct.unpack_from("<qddd", b, at + 8)
        nw = struct.unpack_from("<I", b, at + 40)[0]
        walls = []
        for q in range(min(nw, MAX_WALLS)):
            kind, x0, y0, x1, y1 = struct.unpack_from("<iffff", b, at + 44 + 20 * q)
            walls.append((WALL_KINDS[kind] if 0 <= kind < len(WALL_KINDS) else kind, x0, y0, x1, y1))
        p = at + 44 + 20 * MAX_WALLS
        foot_r = foot_x = 0.0
        if self.version >= 3:
            foot_r, foot_x = struct.unpack_from("<ff", b, p)
            p += 8
        names = ["x", "y", "theta", "speed", "force"] + (["vx", "vy"] if self.version >= 3 else [])
        s = {"step": step, "time_s": time_s, "convergence_m": conv, "backstop_x_m": bx, "walls": walls,
             "foot_radius_m": foot_r, "foot_x_m": foot_x, "vx": None, "vy": None}
        for i, name in enumerate(names):
            s[name] = np.frombuffer(b, "<f4", n, p + 4 * i * n)
        return s


def main(argv):
    if len(argv) != 2:
        print(__doc__)
        return 2
    st = StageFile(argv[1])
    print(f"{argv[1]}: format {st.version}, {st.n} elements, {len(st)} stages, title {st.header.get('title')!r}")
    if len(st):
        s = st[-1]
        print(f"last stage: step {s['step']}, convergence {s['convergence_m']:.1f} m, "
              f"height {float((s['y'] + st.r).max()):.1f} m, walls {[w[0] for w in s['walls']]}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
