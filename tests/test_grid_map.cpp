// Grid map of known point sets equals the expected cells (Eq. (9)).
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "gppc/grid_map.hpp"

using namespace gppc;

TEST(BuildGridMap, KnownPointsFillExpectedCells) {
  ProjectionResult p;
  p.above = {{0.01f, 0.01f, 0.2f}, {0.015f, 0.012f, 0.3f}, {0.25f, 0.11f, 0.1f}};
  p.floor = {Eigen::Vector2f(0.1f, 0.05f), Eigen::Vector2f(0.25f, 0.11f)};
  GridConfig config;
  config.cell_size = 0.02f;
  const GridMap g = buildGridMap(p, config);
  ASSERT_GT(g.cols, 0);
  const auto cellOf = [&](float u, float v) {
    return std::pair{static_cast<int>(std::floor((u - g.origin_u) / g.cell_size)),
                     static_cast<int>(std::floor((v - g.origin_v) / g.cell_size))};
  };
  std::set<std::pair<int, int>> expected_occupied = {cellOf(0.01f, 0.01f), cellOf(0.25f, 0.11f)};
  std::set<std::pair<int, int>> occupied, free;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      if (g.occupied[g.index(c, r)]) occupied.insert({c, r});
      if (g.free[g.index(c, r)]) free.insert({c, r});
    }
  EXPECT_EQ(occupied, expected_occupied);
  // The floor point in an occupied cell does not make it free.
  EXPECT_EQ(free, (std::set<std::pair<int, int>>{cellOf(0.1f, 0.05f)}));
  const auto [c0, r0] = cellOf(0.01f, 0.01f);
  EXPECT_FLOAT_EQ(g.max_height[g.index(c0, r0)], 0.3f);
  EXPECT_EQ(g.occupiedCount(), 2);
}

TEST(BuildGridMap, MatchesBruteForceOnRandomPoints) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-0.5f, 0.7f), h(0.03f, 0.6f);
  ProjectionResult p;
  for (int i = 0; i < 800; ++i) p.above.push_back({u(rng), u(rng), h(rng)});
  const GridMap g = buildGridMap(p, GridConfig{});
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      float top = 0.0f;
      bool any = false;
      for (const auto& q : p.above) {
        const Eigen::Vector2f lo(g.origin_u + c * g.cell_size, g.origin_v + r * g.cell_size);
        if (q.u >= lo.x() && q.u < lo.x() + g.cell_size && q.v >= lo.y() && q.v < lo.y() + g.cell_size)
          any = true, top = std::max(top, q.h);
      }
      ASSERT_EQ(g.occupied[g.index(c, r)] != 0, any) << c << "," << r;
      ASSERT_FLOAT_EQ(g.max_height[g.index(c, r)], top);
    }
}

TEST(BuildGridMap, EmptyProjectionGivesEmptyGrid) {
  const GridMap g = buildGridMap(ProjectionResult{}, GridConfig{});
  EXPECT_EQ(g.cols, 0);
  EXPECT_EQ(g.rows, 0);
}

TEST(BuildGridMap, RejectsNonPositiveCellSize) {
  GridConfig config;
  config.cell_size = 0.0f;
  ProjectionResult p;
  p.above = {{0, 0, 0.1f}};
  EXPECT_THROW((void)buildGridMap(p, config), InvalidArgument);
}
