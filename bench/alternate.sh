#!/usr/bin/env bash
# Compares two builds of bench_frames on one input on a shared machine: runs them in turn,
# ROUNDS times each, FRAMES frames a run, and prints each build's least frame per stage over
# all its runs (alternating spreads the other tenants' load over both builds).
#   bash bench/alternate.sh BENCH_FRAMES_A BENCH_FRAMES_B INPUT [ROUNDS] [FRAMES]
set -euo pipefail
if [[ $# -lt 3 ]]; then
  echo "usage: bash bench/alternate.sh BENCH_FRAMES_A BENCH_FRAMES_B INPUT [ROUNDS] [FRAMES]" >&2
  exit 2
fi
a=$1 b=$2 input=$3 rounds=${4:-10} frames=${5:-40}
runs=$(mktemp)
trap 'rm -f "$runs"' EXIT
for _ in $(seq "$rounds"); do
  for bin in "$a" "$b"; do
    line=$("$bin" "$input" "$frames")  # a failing run stops the script (set -e)
    echo "$bin $line" >> "$runs"
  done
done
python3 - "$runs" <<'PY'
import re, sys
least = {}
for line in open(sys.argv[1]):
    binary = line.split()[0]
    values = [float(v) for v in re.findall(r"(?:ground|project|grid|match|total) ([0-9.]+)", line)]
    least[binary] = [min(x, y) for x, y in zip(least.get(binary, values), values)]
for binary, values in least.items():
    print(binary, " ".join(f"{k} {v:.2f}" for k, v in zip(["ground", "project", "grid", "match", "total"], values)), "ms")
PY
