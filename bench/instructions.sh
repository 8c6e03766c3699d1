#!/usr/bin/env bash
# Instructions of Detector::detect on the given inputs (default: the paper16 VGA frame and the
# 128-beam scan), three frames each, counted by callgrind: unlike times, no other tenant moves
# them, so they compare two versions of a change exactly. Needs valgrind (apt-get install -y
# valgrind). Builds bench_frames like bench/run.sh (Release, no -march=native).
#   bash bench/instructions.sh [INPUT ...]
set -euo pipefail
cd "$(dirname "$0")/.."
command -v valgrind >/dev/null || { echo "bench/instructions.sh: needs valgrind (apt-get install -y valgrind)" >&2; exit 1; }
cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DGPPC_BUILD_BENCH=ON -DGPPC_BUILD_TESTS=OFF >/dev/null
cmake --build build-bench -j"$(nproc)" --target bench_frames >/dev/null
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for input in "${@:-sim_vga_paper16 lidar_128}"; do
  for name in $input; do
    if ! valgrind --tool=callgrind --callgrind-out-file="$out/$name.out" --toggle-collect='gppc::Detector::detect*' \
      build-bench/bench/bench_frames "$name" 3 >/dev/null 2>"$out/$name.err"; then
      grep -h '^bench_frames' "$out/$name.err" >&2 || echo "bench/instructions.sh: $name failed under valgrind" >&2
      exit 1
    fi
    total=$(callgrind_annotate "$out/$name.out" 2>/dev/null | awk '/PROGRAM TOTALS/ {print $1}')
    echo "$name: $total instructions in 3 frames of Detector::detect"
  done
done
