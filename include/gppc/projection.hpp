// Stage 2: remove the plane's points and project the rest orthogonally onto the plane
// (paper, Sec. IV-B, Eq. (3)-(8)).
#pragma once

#include <vector>

#include "gppc/config.hpp"
#include "gppc/types.hpp"

namespace gppc {

/// A 2D frame on the ground plane. Its axes: `axis_u` is the sensor's x axis projected onto
/// the plane (the sensor's y axis if x is nearly normal to it), `axis_v` = normal x axis_u,
/// so (u, v, normal) is right-handed. Seen from above, u points right and v forward for an
/// optical frame; u forward and v left for a LiDAR frame. `origin` is the sensor's foot: the
/// projection of the sensor origin onto the plane.
struct GroundFrame {
  Plane plane;
  Eigen::Vector3f origin = Eigen::Vector3f::Zero();
  Eigen::Vector3f axis_u = Eigen::Vector3f::UnitX();
  Eigen::Vector3f axis_v = Eigen::Vector3f::UnitY();

  [[nodiscard]] static GroundFrame fromPlane(const Plane& plane);
  /// Plane coordinates (u, v) [m] of the orthogonal projection of p.
  [[nodiscard]] Eigen::Vector2f toPlane(const Point3f& p) const {
    const Eigen::Vector3f q = p - origin;
    return {axis_u.dot(q), axis_v.dot(q)};
  }
  /// The sensor-frame point at plane coordinates (u, v) and height h above the plane.
  [[nodiscard]] Point3f toSensor(const Eigen::Vector2f& uv, float h = 0.0f) const {
    return origin + uv.x() * axis_u + uv.y() * axis_v + h * plane.normal;
  }
};

/// Eq. (8) and (3): the nearest point on the plane to p, X = X' + v t with
/// t = -(n.X' + d) / |n|^2.
[[nodiscard]] Point3f projectOntoPlane(const Point3f& p, const Plane& plane);

/// A point above the floor, in plane coordinates, with its height h = n.p + d [m].
struct ProjectedPoint {
  float u = 0.0f;
  float v = 0.0f;
  float h = 0.0f;
};

struct ProjectionResult {
  GroundFrame frame;
  std::vector<ProjectedPoint> above;   ///< points in the height band: the obstacles
  std::vector<Eigen::Vector2f> floor;  ///< floor points (within the ground band): seen free
  int ground_inliers = 0;              ///< points within the ground band (floor count)
  int below = 0;                       ///< points under the floor by more than the band
  int out_of_band = 0;                 ///< points above max_height
};

/// One pass over the cloud: each finite point within the ground band (GroundConfig t(r) or
/// min_height, whichever is higher) is a floor point and is removed; each point between that
/// and max_height is projected and kept with its height; points beyond max_range from the
/// sensor's foot are dropped.
[[nodiscard]] ProjectionResult projectAboveGround(const CloudView& cloud, const Plane& plane,
                                                  const GroundConfig& ground,
                                                  const ProjectionConfig& projection,
                                                  float max_range);

/// The same, into `out`, whose vectors keep their capacity: a loop that passes the same
/// result every frame allocates nothing once the frames stop growing. Fresh megabytes per VGA
/// frame cost more in page faults than the pass itself. (Detector does not store the points:
/// it rasterizes the same points into the same grid in one stage.)
void projectAboveGround(const CloudView& cloud, const Plane& plane, const GroundConfig& ground,
                        const ProjectionConfig& projection, float max_range, ProjectionResult& out);

}  // namespace gppc
