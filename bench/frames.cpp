// bench_frames: one input through Detector::detect frame after frame, and the least time of
// each stage over the frames. On a shared machine the least frame moves far less than the
// median (bench_pipeline's); two builds are compared by alternating their runs
// (bench/alternate.sh), and under callgrind a few frames give the instruction count, which no
// other tenant moves (bench/instructions.sh).
//
//   bench_frames INPUT [FRAMES]   INPUT as bench_pipeline names it (bench_frames --list)
//   GPPC_BENCH_BASELINE=1 bench_frames ...   the baseline kernels (compute.avx2 false)
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "gppc/detector.hpp"
#include "inputs.hpp"

int main(int argc, char** argv) {
  using namespace gppc;
  const std::string name = argc > 1 ? argv[1] : "";
  if (name.empty() || name == "--list" || name == "-h" || name == "--help") {
    std::printf("usage: bench_frames INPUT [FRAMES]\ninputs:");
    for (const std::string& input : bench::inputNames()) std::printf(" %s", input.c_str());
    std::printf("\n");
    return name.empty() ? 2 : 0;
  }
  try {
    const std::optional<bench::Input> made = bench::makeInput(name);
    if (!made) {
      std::fprintf(stderr, "bench_frames: no input named %s (bench_frames --list)\n", name.c_str());
      return 2;
    }
    const int frames = argc > 2 ? std::atoi(argv[2]) : 200;
    if (frames < 1) {
      std::fprintf(stderr, "bench_frames: FRAMES must be a positive number, not %s\n", argv[2]);
      return 2;
    }
    const bench::Input& in = *made;
    DetectorConfig config = bench::configFor(in);
    if (std::getenv("GPPC_BENCH_BASELINE")) config.compute.avx2 = false;
    const Detector detector(config);
    StageTimes least{1e300, 1e300, 1e300, 1e300, 1e300};
    std::size_t found = 0;
    std::vector<double> totals;
    for (int f = 0; f < frames; ++f) {
      const DetectionResult r = detector.detect(in.view());
      const StageTimes& t = r.timing_ms;
      totals.push_back(t.total);
      least = {std::min(least.ground, t.ground), std::min(least.project, t.project),
               std::min(least.grid, t.grid), std::min(least.match, t.match), std::min(least.total, t.total)};
      found = r.casualties.size();
    }
    // The median frame too (the figure), which other tenants move more than the least.
    std::sort(totals.begin(), totals.end());
    std::printf("%s, least of %d frames [ms]: ground %.2f project %.2f grid %.2f match %.2f total %.2f (%zu found); "
                "median frame %.2f\n",
                name.c_str(), frames, least.ground, least.project, least.grid, least.match, least.total, found,
                totals[totals.size() / 2]);
    if (std::getenv("GPPC_BENCH_PERCENTILES"))
      for (int p = 0; p <= 100; p += 10)
        std::printf("  p%d %.2f\n", p, totals[std::min(totals.size() - 1, totals.size() * static_cast<std::size_t>(p) / 100)]);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_frames: %s\n", e.what());
    return 1;
  }
}
