#!/bin/bash
# Paired throughput of two decm binaries: `decm bench` of table1-paper and table1 on 1 and
# 2 threads, the binaries alternating (which goes first swaps every round), ROUNDS rounds.
# Usage: bash docs/bench/bench_paired.sh OLD_DECM NEW_DECM OUT.jsonl [ROUNDS] [STEPS]
# Prints per preset and thread count the medians and the per-round ratio new / old.
set -euo pipefail
old=$1 new=$2 out=$3 rounds=${4:-8} steps=${5:-5000}
cd "$(dirname "$0")/../.."  # the presets are found from the repository root
: > "$out"
for ((r = 1; r <= rounds; ++r)); do
  if ((r % 2)); then order="old new"; else order="new old"; fi
  for p in table1-paper table1; do
    for b in $order; do
      bin=$old; [ "$b" = new ] && bin=$new
      "$bin" bench "$p" --steps "$steps" --threads 1,2 --json 2>/dev/null | grep '^{' |
        sed "s/^{/{\"bin\":\"$b\",\"round\":$r,/" >> "$out"
    done
  done
done
python3 - "$out" <<'PY'
import collections, json, statistics as st, sys
runs = collections.defaultdict(list)
pairs = collections.defaultdict(dict)
for line in open(sys.argv[1]):
    j = json.loads(line)
    v = j["element_steps_per_s"] / 1e6
    runs[(j["preset"], j["threads"], j["bin"])].append(v)
    pairs[(j["preset"], j["threads"], j["round"])][j["bin"]] = v
print("| preset | threads | old | new | new / old, per round: median (range) |")
print("|---|---|---|---|---|")
for p in ("table1-paper", "table1"):
    for t in (1, 2):
        r = [x["new"] / x["old"] for k, x in pairs.items() if k[:2] == (p, t) and len(x) == 2]
        if not r:
            continue
        print(f"| `{p}` | {t} | {st.median(runs[(p, t, 'old')]):.1f} M | {st.median(runs[(p, t, 'new')]):.1f} M "
              f"| {st.median(r):.3f} ({min(r):.3f}-{max(r):.3f}) |")
PY
