// The detector behind a C++17 interface. ROS 1's generated message headers do not compile as
// C++20 (they use std::allocator<void>::rebind, removed in C++20), and gppc's headers need
// C++20 (std::span): the node and its conversions are built as C++17 against this header
// only, and detect_bridge.cpp, built as C++20, is the one place where the two meet.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace gppc::bridge {

using Vec3 = std::array<float, 3>;

/// A cloud as the node received it, row-major when organized.
struct Points {
  std::vector<Eigen::Vector3f> points;  ///< gppc::Point3f; NaN where an organized pixel is empty
  std::vector<std::uint16_t> rings;     ///< per point, the LiDAR beam; empty when not known
  int width = 0, height = 0;            ///< organized size (height > 1), else 0
};

/// gppc::Casualty, field for field.
struct Casualty {
  float score = 0.0f;
  Vec3 center{}, head{}, feet{};
  float length = 0.0f, width = 0.0f;
  std::string pose;
};

struct Result {
  bool ground_found = false;
  std::string ground_reason;  ///< why there is no floor; empty when found
  Vec3 ground_normal{};       ///< toward the sensor
  float ground_offset = 0.0f;
  std::vector<Casualty> casualties;  ///< strongest first
  std::string json;  ///< the JSON line `gppc detect` would print, with `input` = the given name
};

class Detector {
 public:
  /// A YAML config as for `gppc detect --config` (empty: the defaults and the shipped bank).
  /// Throws std::runtime_error with a one-line reason.
  explicit Detector(const std::string& config_path);
  ~Detector();
  Detector(const Detector&) = delete;
  Detector& operator=(const Detector&) = delete;
  [[nodiscard]] Result detect(const Points& cloud, const std::string& input_name) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gppc::bridge
