// Which points of a set lie within, beyond or under a plane's ground band, four at a time: the
// ground stage's refits and its count of points under a candidate floor test every point of its
// sample (ground.refit_size points) against each candidate plane.
#pragma once

#include <algorithm>
#include <cstddef>
#include <span>

#include "gppc/ground_plane.hpp"
#include "lanes.hpp"

namespace gppc::detail {

/// A point's height over the plane and its ground band, four points at a time: each lane is
/// Plane::signedDistance and groundBand operation for operation (Eigen 3.4 sums a 3-vector's
/// dot product as a0 b0 + (a1 b1 + a2 b2)), so the lanes are the scalar values to the bit and
/// every test below keeps the points the scalar test keeps.
struct HeightAndBand {
  Lanes nx, ny, nz, d, threshold, growth;
  HeightAndBand(const Plane& plane, const GroundConfig& config)
      : nx(broadcast(plane.normal.x())), ny(broadcast(plane.normal.y())),
        nz(broadcast(plane.normal.z())), d(broadcast(plane.offset)),
        threshold(broadcast(config.distance_threshold)),
        growth(broadcast(config.noise_growth)) {}
};

/// Calls visit(i) for each point i, in order, for which keep(h, band) is true in its lane (h its
/// signed distance to the plane, band its ground band). The last block is padded with NaN
/// points, whose lanes are never visited.
template <class Keep, class Visit>
void forEachPointWhere(std::span<const Point3f> points, const HeightAndBand& c, Keep keep, Visit visit) {
  static_assert(sizeof(Point3f) == 3 * sizeof(float));
  const std::size_t n = points.size();
  forEachFourPoints(n ? points.data()->data() : nullptr, n, [&](Lanes x, Lanes y, Lanes z, std::size_t first) {
    const Lanes h = (c.nx * x + (c.ny * y + c.nz * z)) + c.d;
    const Lanes band = c.threshold + c.growth * (x * x + (y * y + z * z));
    // The kept lanes among the block's points (not its padding), lowest first.
    const int points_here = static_cast<int>(std::min<std::size_t>(kLanes, n - first));
    for (int bits = laneBits(keep(h, band)) & ((1 << points_here) - 1); bits != 0; bits &= bits - 1)
      visit(first + static_cast<std::size_t>(__builtin_ctz(static_cast<unsigned>(bits))));
  });
}

// The tests, as forEachPointWhere takes them: |h| < band (an inlier of the plane), not |h| <
// 2 band (beyond the band doubled), h < -3 band (clearly under the plane).
inline const auto kWithinBand = [](Lanes h, Lanes band) { return absOf(h) < band; };
inline const auto kBeyondTwoBands = [](Lanes h, Lanes band) { return ~(absOf(h) < 2.0f * band); };
inline const auto kUnderThreeBands = [](Lanes h, Lanes band) { return h < -3.0f * band; };

}  // namespace gppc::detail
