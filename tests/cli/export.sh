#!/usr/bin/env bash
# decm export: a run's stages as VTU with a ParaView collection, as CSV and as a LAMMPS
# dump, read back by VTK's own reader (Debian's python3-vtk9), Python's csv module and
# LAMMPS itself (read_dump), and compared with the stage file as tools/decm_stages.py
# reads it (numpy; checksums with python3-xxhash).
# VTK has no reader for the .pvd collection (ParaView's vtkPVDReader): its XML is parsed
# here and every file it names is opened with VTK.
source "$(dirname "$0")/common.sh"
PY=/usr/bin/python3  # Debian's, where python3-vtk9 and python3-numpy are installed
$PY -c "import vtk, numpy, xxhash" 2>/dev/null || fail "needs Debian's python3-vtk9, python3-numpy, python3-xxhash (.ci/setup installs them)"
"$DECM" run table1-paper "${SMALL[@]}" --steps 1600 --out "$WORK/a" --quiet || fail "run"
out=$("$DECM" export "$WORK/a" --out "$WORK/vtu") || fail "export vtu: $out"
interval=$(echo "$out" | sed -n 's/.*over \([0-9.]*\) m).*/\1/p')
[ -n "$interval" ] || fail "export does not say its interval: $out"
"$DECM" export "$WORK/a" --format csv --out "$WORK/csv" > /dev/null || fail "export csv"
"$DECM" export "$WORK/a" --format csv --at 0.05 --out "$WORK/one" > /dev/null || fail "export --at"
[ "$(ls "$WORK/one" | grep -c '^stage_')" = 1 ] || fail "export --at 0.05 wrote $(ls "$WORK/one")"
out=$("$DECM" export "$WORK/a" --format xyz --out "$WORK/x" 2>&1); code=$?
[ $code -eq 2 ] && echo "$out" | grep -q -- "--format xyz" || fail "a bad --format: exit $code: $out"
out=$("$DECM" export "$WORK/none" --out "$WORK/x" 2>&1); code=$?
[ $code -ne 0 ] && echo "$out" | grep -q "none" || fail "a run that is not there: exit $code: $out"

PYTHONPATH="$(dirname "$0")/../../tools" $PY - "$WORK/a/stages.bin" "$WORK/vtu" "$WORK/csv" "$interval" <<'PY' || fail "read back"
import csv, os, sys, xml.etree.ElementTree as ET
import numpy as np, vtk
from vtk.util.numpy_support import vtk_to_numpy
import decm_stages

st = decm_stages.StageFile(sys.argv[1])
vtu_dir, csv_dir, interval = sys.argv[2], sys.argv[3], float(sys.argv[4])
assert st.version == 3 and len(st) >= 3, (st.version, len(st))
conv = np.array([st[k]["convergence_m"] for k in range(len(st))])

def then_of(k):  # the stage the interval fields are taken from (app/figure_runs.cpp)
    j = min(int(np.argmin(np.abs(conv - (conv[k] - interval)))), k)
    return k - 1 if j == k and k > 0 else j

sets = ET.parse(os.path.join(vtu_dir, "stages.pvd")).getroot().find("Collection").findall("DataSet")
assert len(sets) == len(st), (len(sets), len(st))
times = [float(d.get("timestep")) for d in sets]
assert times == sorted(times) and abs(times[-1] - conv[-1] / 1000) < 1e-6, times
for k, d in enumerate(sets):
    s, t = st[k], st[then_of(k)]
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(os.path.join(vtu_dir, d.get("file")))
    r.Update()
    g = r.GetOutput()
    assert g.GetNumberOfPoints() == st.n and g.GetNumberOfCells() == st.n, d.get("file")
    pts = vtk_to_numpy(g.GetPoints().GetData())
    pd = g.GetPointData()
    a = lambda name: vtk_to_numpy(pd.GetArray(name))
    assert np.array_equal(pts[:, 0], s["x"]) and np.array_equal(pts[:, 1], s["y"]) and not pts[:, 2].any()
    assert np.array_equal(a("radius_m"), st.r) and np.array_equal(a("layer"), st.layer)
    assert np.array_equal(a("initial_height_m"), st.y0) and np.array_equal(a("initial_x_m"), st.x0)
    v = a("velocity_m_s")
    assert np.array_equal(v[:, 0], s["vx"]) and np.array_equal(v[:, 1], s["vy"]) and not v[:, 2].any()
    assert np.array_equal(a("speed_m_s"), s["speed"]) and np.array_equal(a("contact_force_N"), s["force"])
    assert np.array_equal(a("rotation_rad"), s["theta"])
    # uplift over the interval: this stage's height less the earlier one's (float32)
    assert np.allclose(a("uplift_m"), s["y"] - t["y"], atol=1e-3), k
    # the first stage against itself: no uplift, and shifts of rounding alone (d0 in float)
    assert k > 0 or (not a("uplift_m").any() and np.abs(a("neighbour_shift_m")).max() < 1e-3)
    assert g.GetFieldData().GetArray("convergence_m").GetValue(0) == s["convergence_m"]
    assert g.GetFieldData().GetArray("step").GetValue(0) == s["step"]
    with open(os.path.join(csv_dir, "stage_%04d.csv" % k)) as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == st.n
    col = lambda name: np.array([float(row[name]) for row in rows], dtype=np.float32)
    assert np.array_equal(col("x_m"), s["x"]) and np.array_equal(col("vy_m_s"), s["vy"])
    assert np.array_equal(col("uplift_m"), a("uplift_m")) and np.array_equal(col("neighbour_shift_m"), a("neighbour_shift_m"))
with open(os.path.join(csv_dir, "index.csv")) as f:
    index = list(csv.DictReader(f))
assert [int(row["step"]) for row in index] == [st[k]["step"] for k in range(len(st))]
print(f"ok: {len(st)} stages of {st.n} elements read back by VTK and csv, equal to the stage file")
PY
# the LAMMPS dump, read by LAMMPS itself (read_dump of the last snapshot, written back)
command -v lmp > /dev/null || fail "needs LAMMPS (lmp; .ci/setup installs Debian's lammps)"
"$DECM" export "$WORK/a" --format lammps-dump --out "$WORK/dump" > /dev/null || fail "export lammps-dump"
[ "$(grep -c '^ITEM: TIMESTEP' "$WORK/dump/stages.dump")" = 3 ] || fail "the dump does not hold the 3 stages"
last=$(grep -A1 '^ITEM: TIMESTEP' "$WORK/dump/stages.dump" | tail -1)
cat > "$WORK/dump/in.check" <<IN
units si
dimension 2
atom_style sphere
boundary f f p
region box block -1 1 -1 1 -1 1
create_box 1 box
read_dump $WORK/dump/stages.dump $last x y vx vy add keep box yes
write_dump all custom $WORK/dump/back.dump id x y vx vy modify sort id format float %.9g
IN
(cd "$WORK/dump" && lmp -in in.check -log none -screen none) || fail "LAMMPS does not read the dump"
PYTHONPATH="$(dirname "$0")/../../tools" $PY - "$WORK/a/stages.bin" "$WORK/dump/back.dump" <<'PY' || fail "LAMMPS's read-back"
import sys
import numpy as np
import decm_stages
st = decm_stages.StageFile(sys.argv[1])
s = st[-1]
lines = open(sys.argv[2]).read().split("\n")
rows = np.array([[float(v) for v in l.split()] for l in lines[lines.index("ITEM: ATOMS id x y vx vy") + 1:] if l])
assert len(rows) == st.n and np.array_equal(rows[:, 0], np.arange(1, st.n + 1))
for col, name in ((1, "x"), (2, "y"), (3, "vx"), (4, "vy")):
    assert np.array_equal(rows[:, col].astype(np.float32), s[name]), name
print(f"ok: LAMMPS's read_dump gives the last stage's {st.n} positions and velocities")
PY
echo "export: all passed"
