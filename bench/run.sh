#!/usr/bin/env bash
# Builds the benchmarks (Release, no -march=native) and prints the median time per frame of
# gppc and of the PCL/OpenCV reference on each input, with their ratio, from one run, and
# gppc's least frame over all repetitions (steadier than the median on a shared machine).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DGPPC_BUILD_BENCH=ON -DGPPC_BUILD_TESTS=OFF >/dev/null
cmake --build build-bench -j"$(nproc)" --target bench_pipeline >/dev/null
build-bench/bench/bench_pipeline --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_out=build-bench/bench.json --benchmark_out_format=json "$@" >&2
python3 - build-bench/bench.json <<'PY'
import json, sys
benchmarks = json.load(open(sys.argv[1]))["benchmarks"]
t = {b["run_name"].split("/min_time")[0]: b for b in benchmarks if b.get("aggregate_name") == "median"}
# The least frame of all repetitions: the "min" statistic of each repetition's least_ms.
least = {b["run_name"].split("/min_time")[0]: b.get("least_ms", float('nan'))
         for b in benchmarks if b.get("aggregate_name") == "min"}
print(f"{'input':<24} {'points':>8} {'gppc ms':>9} {'least':>7} {'ground':>7} {'project':>8} {'grid':>6} {'match':>7} {'reference ms':>13} {'ratio':>6} {'peak MiB':>9}")
for name in sorted({n.split('/', 1)[1] for n in t if not n.startswith("construct/")}):
    g = t.get(f"gppc/{name}")
    if not g: continue
    st = [t.get(f"gppc_{s}/{name}", {}).get("real_time", float('nan')) for s in ("ground", "project", "grid", "match")]
    ref = t.get(f"reference/{name}")
    r = ref["real_time"] if ref else float('nan')
    fastest = least.get("gppc/" + name, float('nan'))
    print(f"{name:<24} {int(g['points']):>8} {g['real_time']:>9.2f} {fastest:>7.2f} {st[0]:>7.2f} {st[1]:>8.2f} {st[2]:>6.2f} {st[3]:>7.2f} {r:>13.2f} {r / g['real_time']:>6.1f} {g['peak_rss_MiB']:>9.0f}")
for kind in ("camera", "lidar"):
    c = next((b for n, b in t.items() if n.startswith(f"construct/{kind}")), None)
    if c: print(f"building a detector ({kind} preset, {int(c['templates'])} templates rotated at both levels): {c['real_time']:.0f} ms")
PY
