#!/usr/bin/env bash
# decm bench --lammps on a tiny pack: LAMMPS's input is accepted, the settled base force
# agrees, and over 20 m of compression from DECM's settled pack LAMMPS stays within a
# third of the RMS displacement of DECM's positions. Skipped when LAMMPS (`lmp`) is not
# installed (.ci/setup installs Debian's lammps).
source "$(dirname "$0")/common.sh"
command -v lmp > /dev/null || { echo "skip: no lmp (apt-get install lammps)"; exit 0; }
out=$("$DECM" bench table1-paper "${SMALL[@]}" --steps 100 --threads 1 --lammps "$WORK/lmp" --compare-m 20 --json 2>&1) ||
  fail "bench --lammps: $out"
line=$(echo "$out" | grep '"comparison":"lammps"') || fail "no comparison in: $out"
field() { echo "$line" | sed -n "s/.*\"$1\":\([^,}]*\).*/\1/p"; }
rms=$(field rms_displacement_m) diff=$(field rms_diff_lammps_m)
awk -v d="$diff" -v r="$rms" 'BEGIN { exit !(r > 0 && d < r / 3) }' || fail "positions differ by $diff m of $rms m: $line"
base=$(echo "$out" | grep '"engine":"lammps"' | sed -n 's/.*"settled_base_over_weight":\([^,}]*\).*/\1/p')
awk -v b="$base" 'BEGIN { exit !(b > 0.98 && b < 1.02) }' || fail "LAMMPS settled base force / weight $base"
echo "ok: LAMMPS against DECM over 20 m: RMS difference $diff m of $rms m displacement; base force / weight $base"
# --repeat: more rounds, each timing DECM then LAMMPS on a thread count together
out=$("$DECM" bench table1-paper "${SMALL[@]}" --steps 50 --threads 1 --lammps "$WORK/lmp2" --compare-m 0 --repeat 3 2>&1) ||
  fail "bench --repeat: $out"
[ "$(echo "$out" | grep -c '^LAMMPS 1 rank')" = 3 ] || fail "bench --repeat 3: three LAMMPS timings: $out"
[ "$(echo "$out" | grep -c '^threads 1:')" = 3 ] || fail "bench --repeat 3: three DECM timings: $out"
echo "$out" | grep -Eq '^DECM / LAMMPS on 1 thread over 3 rounds: median [0-9.]+ \([0-9.]+-[0-9.]+\)' ||
  fail "bench --repeat: no median: $out"
# one thread against one rank on the same CPU, the rounds taking the CPUs in turn
ours=$(echo "$out" | sed -n 's/^threads 1:.* on CPU \([0-9]*\)$/\1/p' | tr '\n' ' ')
theirs=$(echo "$out" | sed -n 's/^LAMMPS 1 rank:.*; both on CPU \([0-9]*\)$/\1/p' | tr '\n' ' ')
[ "$(echo $ours | wc -w)" = 3 ] && [ "$ours" = "$theirs" ] || fail "bench --repeat 3: CPUs $ours against $theirs: $out"
if [ "$(nproc)" -ge 2 ]; then
  [ "$(echo $ours | tr ' ' '\n' | sort -u | wc -l)" -ge 2 ] || fail "bench --repeat 3: one CPU only ($ours): $out"
fi
echo "ok: --repeat 3: $(echo "$out" | grep median); one against one on CPUs $ours"

