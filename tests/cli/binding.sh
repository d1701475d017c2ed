#!/usr/bin/env bash
# decm restarts itself at start-up to bound libgomp's spin (app/main.cpp). With
# OMP_PROC_BIND or OMP_PLACES set, libgomp has bound the first thread to its first place
# by then; the restart must not leave every thread on that one CPU. Each OpenMP thread
# prints its CPUs (OMP_DISPLAY_AFFINITY); on two or more CPUs the two threads of a run
# must be on different ones.
source "$(dirname "$0")/common.sh"
[ "$(nproc)" -ge 2 ] || { echo "skip: one CPU"; exit 0; }
for env in "OMP_PROC_BIND=true" "OMP_PROC_BIND=spread" "OMP_PLACES=cores"; do
  out=$(env "$env" OMP_DISPLAY_AFFINITY=true OMP_AFFINITY_FORMAT="decm-affinity %n %A" \
    "$DECM" run table1-paper "${SMALL[@]}" --steps 20 --threads 2 --quiet --out "$WORK/b" 2>&1) || fail "$env: $out"
  a0=$(echo "$out" | sed -n 's/^decm-affinity 0 //p' | sort -u | tr '\n' ' ')
  a1=$(echo "$out" | sed -n 's/^decm-affinity 1 //p' | sort -u | tr '\n' ' ')
  [ -n "$a0" ] && [ -n "$a1" ] || fail "$env: no affinity lines: $out"
  [ "$a0" != "$a1" ] || fail "$env: both threads on CPUs $a0"
  echo "ok: $env: thread 0 on $a0, thread 1 on $a1"
  rm -rf "$WORK/b"
done
# decm bench --probe under OMP_PROC_BIND still sees every CPU: it measures the cores'
# distance and puts its copies of the pack (one per CPU) on as many CPUs
b=$(OMP_PROC_BIND=true "$DECM" bench table1-paper "${SMALL[@]}" --steps 20 --threads 2 --probe --json) || fail "bench: $b"
echo "$b" | grep '"threads":2,' | grep -v '"bench"' | grep -q '"core_to_core_ns":null' && fail "bench under OMP_PROC_BIND: no core distance: $b"
copies=$(echo "$b" | grep -c '"bench":"copies"')
[ "$copies" -ge 2 ] && [ "$(echo "$b" | grep '"bench":"copies"' | sed -n 's/.*"cpu":\([0-9]*\).*/\1/p' | sort -u | wc -l)" = "$copies" ] ||
  fail "bench --probe under OMP_PROC_BIND: the copies not on $copies CPUs: $b"
echo "ok: bench under OMP_PROC_BIND=true: the cores' distance measured, the copies on $copies CPUs"
# a user's own single place stays theirs: both threads on it
first=$(sed -n 's/^Cpus_allowed_list:[[:space:]]*\([0-9]*\).*/\1/p' /proc/self/status)
out=$(OMP_PLACES="{$first}" OMP_DISPLAY_AFFINITY=true OMP_AFFINITY_FORMAT="decm-affinity %n %A" \
  "$DECM" run table1-paper "${SMALL[@]}" --steps 20 --threads 2 --quiet --out "$WORK/b" 2>&1) || fail "one place: $out"
[ "$(echo "$out" | sed -n 's/^decm-affinity [01] //p' | sort -u)" = "$first" ] || fail "OMP_PLACES={$first}: $out"
echo "ok: OMP_PLACES={$first}: both threads on CPU $first"
