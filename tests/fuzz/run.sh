#!/usr/bin/env bash
# Runs every fuzz target for SECONDS each (default 60), one after the other, one process
# at a time (docs/FUZZING.md):
#   bash tests/fuzz/run.sh [SECONDS] [TARGET...]     TARGET: preset set snapshot stages
# Builds build-fuzz (clang, -DDECM_FUZZ=ON) if needed, makes the seeds from the presets
# and a tiny run of build/app/decm (or $DECM), and keeps each target's growing corpus in
# build-fuzz/corpus/TARGET. A crash, leak, timeout or sanitizer report stops with exit 1
# and leaves the input in build-fuzz/crashes/; the committed regression inputs in
# tests/fuzz/corpus/TARGET are run first, every time.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(preset set snapshot stages)
jobs="${JOBS:-2}"
fuzz_build="${FUZZ_BUILD:-build-fuzz}"

if [ ! -f "$fuzz_build/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S . -B "$fuzz_build" -DDECM_FUZZ=ON > /dev/null
fi
cmake --build "$fuzz_build" -j"$jobs" > /dev/null

decm="${DECM:-build/app/decm}"
if [ ! -x "$decm" ]; then
  echo "fuzz: no decm at $decm for the seed run; building it in build/" >&2
  [ -f build/CMakeCache.txt ] || cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
  cmake --build build -j"$jobs" --target decm > /dev/null
  decm=build/app/decm
fi
seeds="$fuzz_build/seeds"
bash tests/fuzz/make_seeds.sh "$decm" "$seeds"

# The engine's loops on one OpenMP thread: one core for one fuzzing process. The targets'
# files in memory where there is a tmpfs: each input is written once or twice.
export OMP_NUM_THREADS=1
if [ -z "${TMPDIR:-}" ] && [ -d /dev/shm ] && [ -w /dev/shm ]; then export TMPDIR=/dev/shm; fi
mkdir -p "$fuzz_build/crashes"
status=0
for t in "${targets[@]}"; do
  corpus="$fuzz_build/corpus/$t"
  mkdir -p "$corpus" "tests/fuzz/corpus/$t"
  dict=()
  case "$t" in preset | set) dict=(-dict="$seeds/toml.dict") ;; esac
  echo "== fuzz_$t: ${seconds} s"
  # -timeout: an input that takes 10 s is a hang. -malloc_limit_mb: one allocation of more
  # than 512 MB from files this small is a size field believed.
  if ! "$fuzz_build/tests/fuzz/fuzz_$t" "$corpus" "tests/fuzz/corpus/$t" "$seeds/$t" "${dict[@]}" \
      -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=512 \
      -print_final_stats=1 -artifact_prefix="$fuzz_build/crashes/$t-" 2> "$fuzz_build/fuzz_$t.log"; then
    tail -n 60 "$fuzz_build/fuzz_$t.log" >&2
    echo "== fuzz_$t FAILED: input in $fuzz_build/crashes/, log in $fuzz_build/fuzz_$t.log" >&2
    status=1
    continue
  fi
  # the last status line (inputs, coverage, corpus) and the final counts
  grep -E '^#[0-9]+' "$fuzz_build/fuzz_$t.log" | tail -n 1
  grep -E '^stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)' "$fuzz_build/fuzz_$t.log" |
    tr '\n' ' '
  echo
done
exit $status
