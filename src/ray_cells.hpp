// The cells of straight walks over a grid, four steps at a time in float lanes: the matcher's
// shadow rays (markOccluded() in body_matcher.cpp) take about 90,000 steps a 128-beam scan,
// and rounding two coordinates a step one at a time was a third of its fine level's work; the
// scan fill's triangle edges (scan_surface.cpp) take about 40,000.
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

/// visit(col, row, h) for the points k = 0, 1, ..., steps of the segment from a to b, in order:
/// with t = k / steps, col = roundHalfAway(a.col + t * (b.col - a.col)), row likewise, and
/// h = a.h + t * (b.h - a.h), each in float as a scalar loop writes it (the tests compare with
/// one). For coordinates of magnitude under 2^23 and steps under 2^24.
template <class Visit>
void forEachSegmentPoint(float a_col, float a_row, float a_h, float b_col, float b_row, float b_h, int steps,
                         Visit&& visit) {
  const Lanes col0 = broadcast(a_col), row0 = broadcast(a_row), h0 = broadcast(a_h);
  const Lanes d_col = broadcast(b_col - a_col), d_row = broadcast(b_row - a_row), d_h = broadcast(b_h - a_h);
  const Lanes n = broadcast(static_cast<float>(steps));
  for (int k = 0; k <= steps; k += kLanes) {
    const Lanes t = (broadcast(static_cast<float>(k)) + Lanes{0.0f, 1.0f, 2.0f, 3.0f}) / n;
    const LaneMask col = roundLanes(col0 + t * d_col), row = roundLanes(row0 + t * d_row);
    const Lanes h = h0 + t * d_h;
    const int count = std::min(kLanes, steps - k + 1);
    for (int j = 0; j < count; ++j) visit(static_cast<int>(col[j]), static_cast<int>(row[j]), h[j]);
  }
}

}  // namespace gppc::detail
