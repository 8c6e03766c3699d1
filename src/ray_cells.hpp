// The cells of a straight walk over a grid, four steps at a time in float lanes: the matcher's
// shadow rays (markOccluded() in body_matcher.cpp) take about 90,000 steps a 128-beam scan,
// and rounding two coordinates a step one at a time was a third of its fine level's work.
#pragma once

#include <algorithm>

#include "lanes.hpp"

namespace gppc::detail {

/// A rectangle of cells, [x0, x1) x [y0, y1).
struct CellRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// visit(px, py) for the cells of steps s = 1, 2, ..., steps from cell (x, y) along (dx, dy), in
/// order, up to and without the first that lies outside r: px = roundHalfAway(x + dx * s) and
/// py = roundHalfAway(y + dy * s), each sum in float as a scalar loop writes it (the tests
/// compare with one). For coordinates of magnitude under 2^23 and steps under 2^24, where
/// float(s) + j is float(s + j) and roundLanes() is roundHalfAway().
template <class Visit>
void forEachRayCell(int x, int y, float dx, float dy, int steps, const CellRect& r, Visit&& visit) {
  const Lanes fx = broadcast(static_cast<float>(x)), fy = broadcast(static_cast<float>(y));
  const Lanes ddx = broadcast(dx), ddy = broadcast(dy);
  const LaneMask x0 = LaneMask{} + r.x0, x1 = LaneMask{} + r.x1, y0 = LaneMask{} + r.y0, y1 = LaneMask{} + r.y1;
  for (int s = 1; s <= steps; s += kLanes) {
    const Lanes at = broadcast(static_cast<float>(s)) + Lanes{0.0f, 1.0f, 2.0f, 3.0f};
    const LaneMask px = roundLanes(fx + ddx * at), py = roundLanes(fy + ddy * at);
    const int inside = laneBits((px >= x0) & (px < x1) & (py >= y0) & (py < y1));
    const int n = std::min(kLanes, steps - s + 1);
    // The steps before the first outside r (bit n stands for the steps past the last).
    const int run = __builtin_ctz(static_cast<unsigned>(~inside | 1 << n));
    for (int j = 0; j < run; ++j) visit(static_cast<int>(px[j]), static_cast<int>(py[j]));
    if (run < n) return;
  }
}

}  // namespace gppc::detail
