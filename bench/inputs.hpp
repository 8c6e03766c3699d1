// The benchmarks' inputs, by name: simulated and real VGA frames, LiDAR scans of 16, 64 and
// 128 beams (one with a driver's ring field), the paper16 frame sampled 1-8 times as densely and
// on floors 4-16 m across; and the config each runs. Shared by bench_pipeline (Google Benchmark,
// medians and the reference) and bench_frames (least frames, instruction counts).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "gppc/config.hpp"
#include "gppc/types.hpp"

namespace gppc::bench {

struct Input {
  std::vector<Point3f> points;
  int width = 0, height = 0;
  std::array<float, 3> up = {0, -1, 0};
  float max_range = 0.0f;  // grid.max_range when set [m]
  std::vector<std::uint16_t> rings;  // a LiDAR driver's ring field, when the input has one
  [[nodiscard]] CloudView view() const { return {points, width, height, rings}; }
};

/// The inputs' names, sorted (the real VGA frames only when ../shared/data is there).
std::vector<std::string> inputNames();

/// The input of that name, made afresh; none for a name inputNames() does not give.
std::optional<Input> makeInput(const std::string& name);

/// Every input by name, made once.
const std::map<std::string, Input>& inputs();

/// The LiDAR preset, its bank from the source tree's data/.
DetectorConfig lidarPreset();

/// The config an input runs: the camera defaults, or the LiDAR preset for a scan; its
/// max_range when it sets one.
DetectorConfig configFor(const Input& in);

}  // namespace gppc::bench
