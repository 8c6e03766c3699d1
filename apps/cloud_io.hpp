// Reading clouds from disk (PCD, PLY through PCL's readers; 16-bit depth PNG through OpenCV)
// and writing PCD. PCL stays behind this header: the core never sees it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "gppc/types.hpp"

namespace gppc::io {

/// Pinhole intrinsics of a depth image [px]; depth_scale converts raw units to metres.
struct Intrinsics {
  float fx = 0, fy = 0, cx = 0, cy = 0;
  float depth_scale = 0.001f;
};

/// Parses "fx,fy,cx,cy[,depth_scale]"; throws std::runtime_error on anything else.
[[nodiscard]] Intrinsics parseIntrinsics(const std::string& text);

struct LoadedCloud {
  std::vector<Point3f> points;  ///< invalid points (NaN, inf, zero depth) are NaN
  int width = 0, height = 0;    ///< organized size, 0 when unorganized
  int finite = 0;               ///< finite points
  std::vector<std::uint16_t> rings;  ///< a PCD's or PLY's integer `ring` field; empty without one
  [[nodiscard]] CloudView view() const {
    return {points, height > 1 ? width : 0, height > 1 ? height : 0, rings};
  }
};

/// Loads .pcd, .ply or .png (a depth image, needs intrinsics), and a LiDAR driver's `ring`
/// field when the file has one. Throws std::runtime_error with
/// a one-line reason (missing, a directory, empty, truncated, malformed, no x y z fields, an
/// 8-bit image, ...). Points that are not finite become NaN; a zero depth pixel is NaN.
[[nodiscard]] LoadedCloud loadCloud(const std::string& path,
                                    const std::optional<Intrinsics>& intrinsics);

/// Writes x y z as binary PCD (organized when width * height == points), and with `rings` (one
/// per point) a uint16 `ring` field after them, as a Velodyne or Ouster driver's clouds have.
void savePcd(const std::string& path, const std::vector<Point3f>& points, int width, int height,
             const std::vector<std::uint16_t>& rings = {});

}  // namespace gppc::io
