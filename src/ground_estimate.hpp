// The ground stage as the detector runs it: estimateGroundPlane() without the count of every
// finite point when the plane does not need it.
#pragma once

#include "gppc/ground_plane.hpp"

namespace gppc::detail {

struct GroundEstimate {
  GroundResult result;
  /// Whether result.valid_points is the cloud's whole count of finite points. When not, it is
  /// a lower bound, the plane is the same as with the whole count, and the caller, whose next
  /// pass reads every point, supplies the count (a result without a floor always has it whole).
  bool finite_counted = true;
};

/// estimateGroundPlane(cloud, config) when count_finite_points; otherwise the same plane and
/// result but for valid_points (see GroundEstimate::finite_counted).
[[nodiscard]] GroundEstimate estimateGround(const CloudView& cloud, const GroundConfig& config,
                                            bool count_finite_points);

}  // namespace gppc::detail
