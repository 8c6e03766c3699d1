// Grid map of known point sets equals the expected cells (Eq. (9)).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <vector>
#include <string>

#include "gppc/detector.hpp"
#include "gppc/grid_map.hpp"
#include "gppc/sim/generate.hpp"
#include "cpu_features.hpp"
#include "rasterize_above_ground.hpp"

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

TEST(BuildGridMap, CellsLieOnOneLatticeWhateverElseIsInTheScene) {
  // A point's cell, as a lattice cell (col + origin_u / cell), is floor(u / cell) with or
  // without other points that widen the grid; the corner is a whole number of cells.
  GridConfig config;
  ProjectionResult near, wide;
  near.above = {{0.5099f, -0.2301f, 0.2f}};
  wide.above = {{0.5099f, -0.2301f, 0.2f}, {-3.333f, 2.777f, 0.1f}};
  wide.floor = {Eigen::Vector2f(7.01f, -5.55f)};
  for (const ProjectionResult* p : {&near, &wide}) {
    const GridMap g = buildGridMap(*p, config);
    const float corner_c = g.origin_u / g.cell_size, corner_r = g.origin_v / g.cell_size;
    EXPECT_NEAR(corner_c, std::round(corner_c), 1e-3f);
    EXPECT_NEAR(corner_r, std::round(corner_r), 1e-3f);
    int found = 0;
    for (int r = 0; r < g.rows; ++r)
      for (int c = 0; c < g.cols; ++c)
        if (g.occupied[g.index(c, r)] && g.max_height[g.index(c, r)] == 0.2f) {
          EXPECT_EQ(c + static_cast<int>(std::lround(corner_c)), 25);   // floor(0.5099 / 0.02)
          EXPECT_EQ(r + static_cast<int>(std::lround(corner_r)), -12);  // floor(-0.2301 / 0.02)
          ++found;
        }
    EXPECT_EQ(found, 1);
  }
}

TEST(BuildGridMap, LeavesOutPointsWithoutFiniteCoordinates) {
  ProjectionResult p;
  const float nan = std::nanf(""), inf = std::numeric_limits<float>::infinity();
  p.above = {{0.1f, 0.1f, 0.2f}, {nan, 0.1f, 0.3f}, {0.1f, inf, 0.3f}};
  p.floor = {Eigen::Vector2f(-inf, 0.0f)};
  const GridMap g = buildGridMap(p, GridConfig{});
  EXPECT_EQ(g.cols, 3);  // the one finite point's cell and the padding
  EXPECT_EQ(g.rows, 3);
  EXPECT_EQ(g.occupiedCount(), 1);
  EXPECT_EQ(std::count(g.free.begin(), g.free.end(), std::uint8_t{1}), 0);
}

TEST(BuildGridMap, RejectsPointsTooFarForAGrid) {
  // Far but close together: a small grid, but cells an int cannot number.
  ProjectionResult p;
  p.above = {{1e9f, 1e9f, 0.2f}, {1e9f, 1e9f, 0.3f}};
  EXPECT_THROW((void)buildGridMap(p, GridConfig{}), InvalidArgument);
}

// The detector's one-stage rasterization against the two stages it replaces: the same grid,
// cell for cell and bit for bit, and the same floor count, each way (the canvas twice: it must
// be left empty for the next frame).
namespace {

// Whether projectAboveGround() keeps point p in `above` (its documented tests, one by one).
bool isObstacle(const Point3f& p, const Plane& plane, const DetectorConfig& c) {
  if (!isFinite(p)) return false;
  const float h = plane.signedDistance(p);
  const Eigen::Vector2f uv = GroundFrame::fromPlane(plane).toPlane(p);
  return h >= std::max(groundBand(c.ground, p), c.projection.min_height) && h <= c.projection.max_height &&
         uv.squaredNorm() <= c.grid.max_range * c.grid.max_range;
}

void expectSameAsTwoStages(const CloudView& cloud, const Plane& plane, const DetectorConfig& c) {
  const ProjectionResult p =
      projectAboveGround(cloud, plane, c.ground, c.projection, c.grid.max_range);
  const GridMap staged = buildGridMap(p, c.grid);
  // Each point's obstacle bit, and as many set as the projection keeps.
  std::vector<std::uint8_t> want((cloud.points.size() + 7) / 8, 0);
  for (std::size_t i = 0; i < cloud.points.size(); ++i)
    if (isObstacle(cloud.points[i], plane, c)) want[i / 8] |= static_cast<std::uint8_t>(1u << (i % 8));
  std::size_t set = 0;
  for (const std::uint8_t b : want) set += static_cast<std::size_t>(__builtin_popcount(b));
  EXPECT_EQ(set, p.above.size());
  using detail::RasterWay;
  for (const bool avx2 : {false, true})
  for (const RasterWay way : {RasterWay::kCanvas, RasterWay::kTwoPasses, RasterWay::kCanvas}) {
    SCOPED_TRACE(way == RasterWay::kCanvas ? "canvas" : "two passes");
    SCOPED_TRACE(avx2 ? "AVX2 where the CPU has it" : "baseline SSE2");
    std::vector<std::uint8_t> obstacles(want.size(), 0xA5);  // garbage: every bit must be written
    const detail::RasterizedGround r = detail::rasterizeAboveGround(cloud, plane, c.ground, c.projection, c.grid,
                                                                    way, avx2, obstacles.data());
    EXPECT_EQ(obstacles, want);
    EXPECT_EQ(r.ground_inliers, p.ground_inliers);
    EXPECT_EQ(r.frame.origin, p.frame.origin);
    EXPECT_EQ(r.frame.axis_u, p.frame.axis_u);
    const GridMap& g = r.grid;
    ASSERT_EQ(g.cols, staged.cols);
    ASSERT_EQ(g.rows, staged.rows);
    EXPECT_EQ(g.origin_u, staged.origin_u);
    EXPECT_EQ(g.origin_v, staged.origin_v);
    EXPECT_EQ(g.sensor_height, staged.sensor_height);
    EXPECT_EQ(g.occupied, staged.occupied);
    EXPECT_EQ(g.free, staged.free);
    EXPECT_EQ(g.max_height, staged.max_height);  // exact: the same points reach the same cells
  }
}

}  // namespace

TEST(RasterizeAboveGround, IsProjectionThenGridOnSimulatedFrames) {
  for (const char* protocol : {"paper16", "random", "lidar"}) {
    SCOPED_TRACE(protocol);
    const sim::Sample s = sim::generateScene(protocol, 2, 31337);
    DetectorConfig c;
    if (std::string(protocol) == "lidar") c.ground.up = {0, 0, 1}, c.ground.noise_growth = 0;
    const CloudView cloud{s.cloud.points, s.cloud.width, s.cloud.height};
    const GroundResult ground = estimateGroundPlane(cloud, c.ground);
    ASSERT_TRUE(ground.found);
    const detail::RasterizedGround r =
        detail::rasterizeAboveGround(cloud, ground.plane, c.ground, c.projection, c.grid);
    EXPECT_GT(r.grid.occupiedCount(), 200);  // a body and more, not an empty scene
    expectSameAsTwoStages(cloud, ground.plane, c);
  }
}

TEST(RasterizeAboveGround, TheCanvasIsLeftEmptyForTheNextFrame) {
  // A frame through the canvas, then a sparse one over the same floor, widened by four floor
  // points beyond the first frame's grid: every cell the first marked and the second does not
  // must read empty again (a clear one row or column short leaves some of them marked).
  const sim::Sample s = sim::generateScene("paper16", 2, 31337);
  DetectorConfig c;
  const CloudView full{s.cloud.points, s.cloud.width, s.cloud.height};
  const GroundResult ground = estimateGroundPlane(full, c.ground);
  ASSERT_TRUE(ground.found);
  using detail::RasterWay;
  const GridMap first =
      detail::rasterizeAboveGround(full, ground.plane, c.ground, c.projection, c.grid, RasterWay::kCanvas).grid;
  std::vector<Point3f> sparse;
  for (std::size_t i = 0; i < s.cloud.points.size(); i += 97) sparse.push_back(s.cloud.points[i]);
  const GroundFrame f = GroundFrame::fromPlane(ground.plane);
  const float u0 = first.origin_u - 0.3f, v0 = first.origin_v - 0.3f;
  const float u1 = first.origin_u + first.cols * first.cell_size + 0.3f;
  const float v1 = first.origin_v + first.rows * first.cell_size + 0.3f;
  for (const auto& uv : {Eigen::Vector2f(u0, v0), Eigen::Vector2f(u1, v0), Eigen::Vector2f(u0, v1),
                         Eigen::Vector2f(u1, v1)})
    sparse.push_back(f.toSensor(uv, 0.0f));
  const CloudView few{sparse, 0, 0};
  const GridMap staged = buildGridMap(
      projectAboveGround(few, ground.plane, c.ground, c.projection, c.grid.max_range), c.grid);
  ASSERT_GT(staged.cols, first.cols);  // the second grid holds the first's every cell
  ASSERT_GT(staged.rows, first.rows);
  EXPECT_LT(4 * staged.occupiedCount(), first.occupiedCount());  // most cells unmarked now
  const GridMap g =
      detail::rasterizeAboveGround(few, ground.plane, c.ground, c.projection, c.grid, RasterWay::kCanvas).grid;
  ASSERT_EQ(g.cols, staged.cols);
  ASSERT_EQ(g.rows, staged.rows);
  EXPECT_EQ(g.occupied, staged.occupied);
  EXPECT_EQ(g.free, staged.free);
  EXPECT_EQ(g.max_height, staged.max_height);
}

TEST(RasterizeAboveGround, IsProjectionThenGridOnEveryKindOfPoint) {
  // Points under the floor, in the band, between the band and min_height, kept, above
  // max_height, beyond max_range, and with NaN or infinite coordinates, over a tilted plane
  // (and one along an axis, below)
  // with a band that grows with range; 1003 points, so the last three go through the padded
  // block, and the point farthest along u is the very last.
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> xy(-4.0f, 4.0f), height(-0.2f, 0.9f);
  std::uniform_int_distribution<int> kind(0, 19);
  const Plane plane{Eigen::Vector3f(0.1f, 0.95f, -0.2f).normalized(), 1.1f};
  const GroundFrame f = GroundFrame::fromPlane(plane);
  std::vector<Point3f> points;
  const float inf = std::numeric_limits<float>::infinity(), nan = std::nanf("");
  for (int i = 0; i < 1002; ++i) {
    Point3f p = f.toSensor(Eigen::Vector2f(xy(rng), xy(rng)), height(rng));
    switch (kind(rng)) {
      case 0: p.x() = nan; break;
      case 1: p.y() = i % 2 ? inf : -inf; break;
      case 2: p.z() = -inf; break;
      case 3: p = f.toSensor(Eigen::Vector2f(xy(rng), xy(rng)), 0.0f); break;  // on the floor
      default: break;
    }
    points.push_back(p);
  }
  points.push_back(f.toSensor(Eigen::Vector2f(4.5f, 0.3f), 0.2f));
  DetectorConfig c;
  c.ground.noise_growth = 0.01f;
  c.grid.max_range = 5.0f;
  const CloudView cloud{points, 0, 0};
  expectSameAsTwoStages(cloud, plane, c);
  const detail::RasterizedGround r =
      detail::rasterizeAboveGround(cloud, plane, c.ground, c.projection, c.grid);
  EXPECT_GT(r.grid.origin_u + r.grid.cols * r.grid.cell_size, 4.5f);  // the last point's cell
  EXPECT_GT(r.ground_inliers, 30);
  // A plane whose normal is exactly an axis: the frame's other two axes have a zero in that
  // coordinate, so a point at y = -inf has NaN plane coordinates and height -inf: its height
  // passes the floor's test (with a band that grows with range), and only the range test, false
  // on NaN, keeps it out.
  expectSameAsTwoStages(cloud, Plane{Eigen::Vector3f::UnitY(), 1.1f}, c);
  // Below the floor only: no cells, as buildGridMap gives for an empty projection.
  const std::vector<Point3f> under = {f.toSensor(Eigen::Vector2f(1, 1), -0.5f)};
  expectSameAsTwoStages(CloudView{under, 0, 0}, plane, c);
  EXPECT_EQ(detail::rasterizeAboveGround(CloudView{under, 0, 0}, plane, c.ground, c.projection,
                                         c.grid).grid.cols, 0);
}

TEST(RasterizeAboveGround, TheAvx2PassGivesTheBaselineGridForEveryTailLength) {
  // Clouds of 1 to 40 points: every length of the padded last block of four and of eight, on
  // points of every kind (floor, obstacle, too high, under the floor, NaN). The baseline
  // (four at a time) is checked against the two stages above; here the AVX2 pass must give its
  // grid and counts exactly.
  if (!detail::avx2Available()) GTEST_SKIP() << "no AVX2 on this CPU (or build): only the baseline pass runs";
  std::mt19937 rng(21);
  std::uniform_real_distribution<float> xy(-2.0f, 2.0f), height(-0.1f, 0.8f);
  const Plane plane{Eigen::Vector3f(0.05f, -0.98f, 0.1f).normalized(), 0.9f};
  const GroundFrame f = GroundFrame::fromPlane(plane);
  DetectorConfig c;
  for (std::size_t n = 1; n <= 40; ++n) {
    SCOPED_TRACE(n);
    std::vector<Point3f> points;
    for (std::size_t i = 0; i < n; ++i) {
      Point3f p = f.toSensor(Eigen::Vector2f(xy(rng), xy(rng)), i % 3 == 0 ? 0.0f : height(rng));
      if (i % 11 == 5) p.y() = std::nanf("");
      points.push_back(p);
    }
    const CloudView cloud{points, 0, 0};
    for (const auto way : {detail::RasterWay::kCanvas, detail::RasterWay::kTwoPasses}) {
      const auto base = detail::rasterizeAboveGround(cloud, plane, c.ground, c.projection, c.grid, way, false);
      const auto wide = detail::rasterizeAboveGround(cloud, plane, c.ground, c.projection, c.grid, way, true);
      EXPECT_EQ(wide.ground_inliers, base.ground_inliers);
      EXPECT_EQ(wide.finite_points, base.finite_points);
      ASSERT_EQ(wide.grid.cols, base.grid.cols);
      ASSERT_EQ(wide.grid.rows, base.grid.rows);
      EXPECT_EQ(wide.grid.origin_u, base.grid.origin_u);
      EXPECT_EQ(wide.grid.origin_v, base.grid.origin_v);
      EXPECT_EQ(wide.grid.occupied, base.grid.occupied);
      EXPECT_EQ(wide.grid.free, base.grid.free);
      EXPECT_EQ(wide.grid.max_height, base.grid.max_height);
    }
  }
}
