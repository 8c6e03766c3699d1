#include "gppc/projection.hpp"

#include <algorithm>
#include <cmath>

#include "gppc/ground_plane.hpp"

namespace gppc {

GroundFrame GroundFrame::fromPlane(const Plane& plane) {
  GroundFrame frame;
  frame.plane = plane;
  frame.origin = projectOntoPlane(Point3f::Zero(), plane);
  const Eigen::Vector3f& n = plane.normal;
  Eigen::Vector3f u = Eigen::Vector3f::UnitX() - n.x() * n;
  if (u.squaredNorm() < 1e-4f) u = Eigen::Vector3f::UnitY() - n.y() * n;
  frame.axis_u = u.normalized();
  frame.axis_v = n.cross(frame.axis_u).normalized();
  return frame;
}

Point3f projectOntoPlane(const Point3f& p, const Plane& plane) {
  // Eq. (7)-(8): w = v t with t = (a d + b e + c f - a x0 - b y0 - c z0) / (a^2 + b^2 + c^2);
  // with the plane written n.X + d = 0 the numerator is -(n.X' + d).
  const float t = -plane.signedDistance(p) / plane.normal.squaredNorm();
  return p + t * plane.normal;
}

ProjectionResult projectAboveGround(const CloudView& cloud, const Plane& plane,
                                    const GroundConfig& ground,
                                    const ProjectionConfig& projection, float max_range) {
  ProjectionResult result;
  projectAboveGround(cloud, plane, ground, projection, max_range, result);
  return result;
}

void projectAboveGround(const CloudView& cloud, const Plane& plane, const GroundConfig& ground,
                        const ProjectionConfig& projection, float max_range, ProjectionResult& result) {
  result.frame = GroundFrame::fromPlane(plane);
  result.above.clear();
  result.floor.clear();
  result.ground_inliers = result.below = result.out_of_band = 0;
  const GroundFrame& f = result.frame;
  const float max_range2 = max_range * max_range;
  result.above.reserve(cloud.points.size() / 8);
  result.floor.reserve(cloud.points.size() / 2);
  for (const Point3f& p : cloud.points) {
    if (!isFinite(p)) continue;
    const float h = plane.signedDistance(p);
    const float band = groundBand(ground, p);
    if (h < -band) {
      ++result.below;
      continue;
    }
    // The height along the normal is all that the projection removes, so (u, v) of the
    // projected point are those of p itself: the projection is exact, not approximated.
    const Eigen::Vector2f uv = f.toPlane(p);
    if (uv.squaredNorm() > max_range2) continue;
    if (h < band) {
      ++result.ground_inliers;
      result.floor.push_back(uv);
    } else if (h < projection.min_height) {
      // Above the band but below the kept heights: neither floor nor obstacle.
    } else if (h <= projection.max_height) {
      result.above.push_back({uv.x(), uv.y(), h});
    } else {
      ++result.out_of_band;
    }
  }
}

}  // namespace gppc
