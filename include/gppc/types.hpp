// Plain types at the library boundary: points, cloud views and planes.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>

namespace gppc {

/// A 3D point in metres, in the frame of the sensor that produced it.
using Point3f = Eigen::Vector3f;

/// A non-owning view of a point cloud. Points may be non-finite (NaN holes of an organized
/// depth image); every stage skips them. When the cloud is organized, width * height equals
/// the number of points and points are stored row by row.
struct CloudView {
  std::span<const Point3f> points;
  int width = 0;   ///< columns of an organized cloud; 0 when unorganized
  int height = 0;  ///< rows of an organized cloud; 0 when unorganized
  /// Per point, the beam of a spinning LiDAR that returned it (a driver's `ring` field),
  /// numbered in elevation order, either way up; empty when not known.
  std::span<const std::uint16_t> rings = {};

  [[nodiscard]] bool organized() const {
    return width > 0 && height > 1 && static_cast<std::size_t>(width) * height == points.size();
  }
};

/// The plane n.p + d = 0, with n a unit vector. For the ground, n points from the floor toward
/// the sensor, so d (the signed distance of the sensor origin) is the sensor's height [m].
struct Plane {
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
  float offset = 0.0f;

  /// Signed distance of p from the plane [m], positive on the side the normal points to.
  [[nodiscard]] float signedDistance(const Point3f& p) const { return normal.dot(p) + offset; }
};

/// Thrown for arguments a stage cannot work with (absurd config values, mismatched sizes).
/// The message is one line that names the offending value.
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

[[nodiscard]] inline bool isFinite(const Point3f& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

}  // namespace gppc
