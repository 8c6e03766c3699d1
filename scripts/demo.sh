#!/usr/bin/env bash
# Installs what gppc needs (Debian 12), builds it, renders a scene of the paper's experiment and
# runs `gppc detect` on it: JSON on stdout, the grid-map picture in out/demo/png/.
set -euo pipefail
cd "$(dirname "$0")/.."
if command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends $(cat .ci/apt-packages.txt)
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
build/gppc sim --protocol paper16 --count 16 --seed 2024 --out out/demo
build/gppc detect --png out/demo/png out/demo/paper16_00005.pcd
echo "grid map: out/demo/png/paper16_00005.png" >&2
