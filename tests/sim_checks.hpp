// Checks shared by the simulator's tests: a person's rendered points against its ground truth.
#pragma once

#include <algorithm>
#include <cmath>

#include "gppc/sim/generate.hpp"

namespace gppc::sim::check {

struct BodyPoints {
  int count = 0;    ///< finite points that hit the person
  int outside = 0;  ///< of those, how many lie outside the truth's footprint (with the margins)
  float lowest = 1e9f, highest = -1e9f;  ///< their heights above the truth's floor [m]
};

/// Person `k`'s points: heights above the truth's floor, and whether their foot on the floor
/// lies within the truth's length x width about its centre (plus the margins) [m].
inline BodyPoints bodyPoints(const Sample& s, int k, float along_margin, float across_margin) {
  const PersonTruth& gt = s.truth.people.at(k);
  const Eigen::Vector3f axis = (gt.head - gt.feet).normalized();
  const Eigen::Vector3f across = s.truth.floor.normal.cross(axis);
  BodyPoints out;
  for (std::size_t i = 0; i < s.cloud.points.size(); ++i) {
    const Point3f& p = s.cloud.points[i];
    if (s.cloud.hit_person[i] != k || !isFinite(p)) continue;
    const float h = s.truth.floor.signedDistance(p);
    out.lowest = std::min(out.lowest, h), out.highest = std::max(out.highest, h);
    const Eigen::Vector3f q = p - h * s.truth.floor.normal - gt.center;
    out.outside += std::abs(q.dot(axis)) > 0.5f * gt.length + along_margin ||
                   std::abs(q.dot(across)) > 0.5f * gt.width + across_margin;
    ++out.count;
  }
  return out;
}

}  // namespace gppc::sim::check
