// The shadow rays' walk and the scan fill's edges in float lanes (src/ray_cells.hpp) against the
// scalar loops they replace: the same cells in the same order for every ray and edge, with
// steps on exact halves, rays that leave the rectangle on any side and on their first step,
// and walks of 0 to 9 steps.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "ray_cells.hpp"
#include "rounding.hpp"

namespace {

using gppc::detail::CellRect;
using Cells = std::vector<std::pair<int, int>>;

// The loop markOccluded() had: a step's coordinates in float, rounded half away from zero, up
// to the first cell outside r.
Cells oneByOne(int x, int y, float dx, float dy, int steps, const CellRect& r) {
  Cells out;
  for (int s = 1; s <= steps; ++s) {
    const int px = static_cast<int>(gppc::detail::roundHalfAway(x + dx * s));
    const int py = static_cast<int>(gppc::detail::roundHalfAway(y + dy * s));
    if (px < r.x0 || py < r.y0 || px >= r.x1 || py >= r.y1) break;
    out.emplace_back(px, py);
  }
  return out;
}

Cells inLanes(int x, int y, float dx, float dy, int steps, const CellRect& r) {
  Cells out;
  gppc::detail::forEachRayCell(x, y, dx, dy, steps, r, [&](int px, int py) { out.emplace_back(px, py); });
  return out;
}

TEST(RayCells, AreTheScalarLoopsCellsOnRandomRays) {
  std::mt19937 rng(4242);
  std::uniform_int_distribution<int> corner(-300, 300), side(1, 200), length(0, 180);
  std::uniform_real_distribution<float> angle(-3.1416f, 3.1416f);
  std::size_t cells = 0, stopped = 0;
  for (int i = 0; i < 20000; ++i) {
    const int bx = corner(rng), by = corner(rng);
    const CellRect box{bx, by, bx + side(rng), by + side(rng)};
    // Starts inside, on the edge and a little outside the rectangle.
    std::uniform_int_distribution<int> sx(box.x0 - 2, box.x1 + 1), sy(box.y0 - 2, box.y1 + 1);
    const int x = sx(rng), y = sy(rng);
    const float a = angle(rng);
    // Every third ray along a direction whose steps land on halves (0.5, 1.5, ...).
    const float dx = i % 3 == 0 ? 0.5f : std::cos(a), dy = i % 3 == 0 ? (i % 2 ? -1.5f : 0.0f) : std::sin(a);
    const int steps = i % 7 == 0 ? i % 10 : length(rng);
    const Cells want = oneByOne(x, y, dx, dy, steps, box);
    ASSERT_EQ(inLanes(x, y, dx, dy, steps, box), want) << "ray " << i;
    cells += want.size();
    stopped += want.size() < static_cast<std::size_t>(std::max(steps, 0));
  }
  // The rays walk far and are cut at the edges often: both branches of the walk are exercised.
  EXPECT_GT(cells, 300000u);
  EXPECT_GT(stopped, 5000u);
}

TEST(RayCells, RoundHalvesAwayFromZero) {
  // From (0, 0) along (-0.5, 0.5): steps at -0.5 and 0.5, -1 and 1, -1.5 and 1.5, ...
  const Cells got = inLanes(0, 0, -0.5f, 0.5f, 6, CellRect{-10, -10, 10, 10});
  EXPECT_EQ(got, (Cells{{-1, 1}, {-1, 1}, {-2, 2}, {-2, 2}, {-3, 3}, {-3, 3}}));
  // A ray whose first step leaves the rectangle visits nothing; one whose fifth does, four.
  EXPECT_TRUE(inLanes(0, 0, 1.0f, 0.0f, 8, CellRect{0, 0, 1, 1}).empty());
  EXPECT_EQ(inLanes(0, 0, 1.0f, 0.0f, 8, CellRect{0, 0, 5, 1}).size(), 4u);
}

struct Point {
  int col, row;
  float h;
  bool operator==(const Point&) const = default;
};

TEST(RayCells, SegmentPointsAreTheScalarLoopsOnRandomEdges) {
  std::mt19937 rng(77);
  std::uniform_real_distribution<float> at(-600.0f, 600.0f), offset(-40.0f, 40.0f), height(-0.1f, 1.5f);
  std::size_t points = 0;
  for (int i = 0; i < 20000; ++i) {
    const float ac = at(rng), ar = at(rng), ah = height(rng);
    // Every fourth edge between cell centres and halves, so that rounding meets exact halves.
    const bool halves = i % 4 == 0;
    const float bc = halves ? std::round(ac) + 0.5f * std::round(offset(rng)) : ac + offset(rng);
    const float br = halves ? std::round(ar) - 0.5f * std::round(offset(rng)) : ar + offset(rng);
    const float a_col = halves ? std::round(ac) : ac, a_row = halves ? std::round(ar) : ar, bh = height(rng);
    const int steps = std::max(1, static_cast<int>(std::ceil(2.0f * std::hypot(a_col - bc, a_row - br))));
    // The loop the scan fill's drawEdge had.
    std::vector<Point> want;
    for (int k = 0; k <= steps; ++k) {
      const float t = static_cast<float>(k) / steps;
      want.push_back({static_cast<int>(gppc::detail::roundHalfAway(a_col + t * (bc - a_col))),
                      static_cast<int>(gppc::detail::roundHalfAway(a_row + t * (br - a_row))), ah + t * (bh - ah)});
    }
    std::vector<Point> got;
    gppc::detail::forEachSegmentPoint(a_col, a_row, ah, bc, br, bh, steps,
                                      [&](int c, int r, float h) { got.push_back({c, r, h}); });
    ASSERT_EQ(got, want) << "edge " << i;
    points += got.size();
  }
  EXPECT_GT(points, 1000000u);
}

}  // namespace
