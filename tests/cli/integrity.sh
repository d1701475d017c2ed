#!/usr/bin/env bash
# Damaged run files are reported, never drawn or read as if sound: every stage record
# has a checksum (render, movie and figure name the file and the record), a stage file
# cut short is reported, `decm info RUN_DIR` checks every file of a run (exit 1 when one
# is damaged); stage files of format 1 (no checksums) are still read, and a run resumed
# on one writes it again in format 3.
source "$(dirname "$0")/common.sh"
"$DECM" run table1-paper "${SMALL[@]}" --steps 1600 --out "$WORK/a" --quiet || fail "run"
out=$("$DECM" info "$WORK/a") || fail "info on a sound run: exit $?: $out"
echo "$out" | grep -q "DAMAGED" && fail "info finds damage in a sound run: $out"
for f in config.toml snapshot.bin stages.bin metrics.csv faults.csv summary.json; do
  echo "$out" | grep -q "^  $f  *ok" || fail "info does not check $f: $out"
done
echo "ok: info on a sound run: $(echo "$out" | grep stages.bin)"

# python3 edits bytes: flip(file, offset), and the offsets of a stage file's records
py() { python3 - "$@"; }
record_offset() {  # record_offset FILE K: where record K starts
  py "$1" "$2" <<'PY'
import struct, sys
b = open(sys.argv[1], 'rb').read()
ver, n, mb = struct.unpack_from('<III', b, 8)
head = 20 + mb + 16 * n + (8 if ver >= 2 else 0)
fields = 7 if ver >= 3 else 5  # per element: x, y, theta, speed, force (format 3: vx, vy)
rec = 4 + 4 + 8 * 4 + 4 + 8 * 20 + (8 if ver >= 3 else 0) + 4 * fields * n + (8 if ver >= 2 else 0)
print(head + int(sys.argv[2]) * rec)
PY
}
flip() {  # flip FILE OFFSET
  py "$1" "$2" <<'PY'
import sys
p, o = sys.argv[1], int(sys.argv[2])
b = bytearray(open(p, 'rb').read()); b[o] ^= 0x40; open(p, 'wb').write(b)
PY
}

# 1. a flipped byte in record 1 (of 0..2): render, movie, figure and info name it
cp -r "$WORK/a" "$WORK/flip"
flip "$WORK/flip/stages.bin" $(( $(record_offset "$WORK/flip/stages.bin" 1) + 300 ))
for cmd in "render $WORK/flip --out $WORK/pics" "movie $WORK/flip --out $WORK/m.mp4" "figure fig5 $WORK/flip --out $WORK/f.png"; do
  # shellcheck disable=SC2086
  out=$("$DECM" $cmd 2>&1); code=$?
  [ $code -eq 1 ] && echo "$out" | grep -qF "stages.bin: record 1 (stage 1) is damaged (checksum)" ||
    fail "$cmd on a damaged record: exit $code: $out"
done
[ ! -e "$WORK/m.mp4" ] && [ ! -e "$WORK/f.png" ] || fail "a picture was made of a damaged stage file"
out=$("$DECM" info "$WORK/flip"); code=$?
[ $code -eq 1 ] && echo "$out" | grep "stages.bin" | grep -q "DAMAGED.*record 1" || fail "info on a damaged record: $code: $out"
out=$("$DECM" info "$WORK/flip/stages.bin" 2>&1); [ $? -eq 1 ] || fail "info stages.bin on a damaged record: $out"
echo "ok: a damaged stage record is named: $(echo "$out" | tail -1)"
# the header too
cp -r "$WORK/a" "$WORK/head"
flip "$WORK/head/stages.bin" 40
out=$("$DECM" render "$WORK/head" --out "$WORK/pics" 2>&1); code=$?
[ $code -eq 1 ] && echo "$out" | grep -qF "header is damaged" || fail "render on a damaged header: $code: $out"

# 2. cut short: reported (render says so and draws the complete records; info: exit 1)
cp -r "$WORK/a" "$WORK/cut"
size=$(stat -c %s "$WORK/cut/stages.bin")
truncate -s $((size - 1000)) "$WORK/cut/stages.bin"
out=$("$DECM" render "$WORK/cut" --size 64x0 --out "$WORK/cutpics" 2>&1) || fail "render of a cut stage file: $out"
echo "$out" | grep -qF "record 2 is cut short" || fail "render does not report the cut record: $out"
out=$("$DECM" info "$WORK/cut"); code=$?
[ $code -eq 1 ] && echo "$out" | grep "stages.bin" | grep -q "DAMAGED.*record 2 is cut short" || fail "info on a cut stage file: $code: $out"
echo "ok: a stage file cut short is reported"

# 3. the other files: snapshot, metrics.csv, summary.json, config.toml
cp -r "$WORK/a" "$WORK/snap"; flip "$WORK/snap/snapshot.bin" 5000
out=$("$DECM" info "$WORK/snap"); [ $? -eq 1 ] && echo "$out" | grep "snapshot.bin" | grep -q "DAMAGED.*checksum" || fail "info, snapshot: $out"
out=$("$DECM" run table1-paper "${SMALL[@]}" --steps 3200 --out "$WORK/snap" --resume 2>&1); [ $? -eq 1 ] && echo "$out" | grep -q "snapshot is damaged" ||
  fail "resume from a damaged snapshot: $out"
cp -r "$WORK/a" "$WORK/nan"; sed -i '3s/^\([0-9]*\),[^,]*,/\1,nan,/' "$WORK/nan/metrics.csv"
out=$("$DECM" info "$WORK/nan"); [ $? -eq 1 ] && echo "$out" | grep "metrics.csv" | grep -q "line 3, column time_s: 'nan'" || fail "info, metrics: $out"
cp -r "$WORK/a" "$WORK/sum"; truncate -s 100 "$WORK/sum/summary.json"
out=$("$DECM" info "$WORK/sum"); [ $? -eq 1 ] && echo "$out" | grep "summary.json" | grep -q "DAMAGED.*not valid JSON" || fail "info, summary: $out"
cp -r "$WORK/a" "$WORK/cfg"; echo "[pack]\nrows = = 2" >> "$WORK/cfg/config.toml"
out=$("$DECM" info "$WORK/cfg"); [ $? -eq 1 ] && echo "$out" | grep "config.toml" | grep -q "DAMAGED" || fail "info, config: $out"
cp -r "$WORK/a" "$WORK/gone"; rm "$WORK/gone/metrics.csv"
out=$("$DECM" info "$WORK/gone"); [ $? -eq 1 ] && echo "$out" | grep "metrics.csv" | grep -q "DAMAGED.*missing" || fail "info, missing: $out"
echo "ok: info names each damaged file"

# 4. format 1 (no checksums, no foot, no velocities) is still read; a run resumed on it
# goes on in format 3 and ends with the positions, rotations, speeds and forces of the
# stage file an uninterrupted run writes (the kept records have no velocities to give)
to_v1() {
  py "$1" <<'PY'
import struct, sys
p = sys.argv[1]; b = open(p, 'rb').read()
ver, n, mb = struct.unpack_from('<III', b, 8)
assert ver == 3
head = 20 + mb + 16 * n
walls = 4 + 4 + 8 * 4 + 4 + 8 * 20      # magic, size, step .. backstop, nwalls, walls
rec3 = walls + 8 + 28 * n + 8           # + foot, 7 fields, checksum
rec1 = walls + 20 * n                   # 5 fields
out = bytearray(b[:head]); struct.pack_into('<I', out, 8, 1)
k = head + 8
while k + rec3 <= len(b):
    r = bytearray(b[k:k + walls]) + b[k + walls + 8:k + walls + 8 + 20 * n]
    struct.pack_into('<I', r, 4, rec1); out += r; k += rec3
open(p, 'wb').write(out)
PY
}
same_elements() {  # same_elements A B: every record's x, y, theta, speed and force equal
  py "$1" "$2" <<'PY'
import struct, sys
def records(p):
    b = open(p, 'rb').read()
    ver, n, mb = struct.unpack_from('<III', b, 8)
    assert ver == 3, ver
    k = 20 + mb + 16 * n + 8
    out = []
    while k < len(b):
        size = struct.unpack_from('<I', b, k + 4)[0]
        at = k + 4 + 4 + 8 * 4 + 4 + 8 * 20 + 8
        out.append(b[at:at + 20 * n]); k += size
    return out
a, c = records(sys.argv[1]), records(sys.argv[2])
sys.exit(0 if a == c and a else 1)
PY
}
cp -r "$WORK/a" "$WORK/v1"; to_v1 "$WORK/v1/stages.bin"
out=$("$DECM" info "$WORK/v1/stages.bin") || fail "info on a format 1 stage file: $out"
echo "$out" | grep -q "3 records" || fail "format 1: $out"
"$DECM" render "$WORK/v1" --size 64x0 --stages -1 --out "$WORK/v1pics" > /dev/null 2>&1 || fail "render of a format 1 stage file"
"$DECM" run table1-paper "${SMALL[@]}" --steps 3200 --out "$WORK/v1" --resume --quiet || fail "resume on a format 1 stage file"
"$DECM" run table1-paper "${SMALL[@]}" --steps 3200 --out "$WORK/straight" --quiet || fail "straight run"
same_elements "$WORK/v1/stages.bin" "$WORK/straight/stages.bin" || fail "format 1 resumed: its elements differ from a straight run's"
"$DECM" info "$WORK/v1" | grep stages.bin | grep -q "format 3" || fail "resumed format 1 file is not format 3"
echo "ok: format 1 read, and written again as format 3 on resume"
echo "integrity: all passed"
