// The scan image of a spinning LiDAR and the surface filled between its returns, against known
// geometry: synthetic scans whose beams and columns are known, planes whose cells are known, and
// a rendered person whose footprint is known.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "gppc/detector.hpp"
#include "gppc/scan_surface.hpp"
#include "gppc/sim/scene.hpp"

using namespace gppc;

namespace {

constexpr float kDeg = static_cast<float>(M_PI / 180.0);

struct SyntheticScan {
  std::vector<Point3f> points;
  std::vector<int> beam, step;  // per point
};

/// Returns of `beams` beams over [-15, 15] deg at azimuth steps of `step_deg` starting at
/// `phase_deg`, at random ranges, with a share dropped and the order shuffled (an unorganized
/// driver's output).
SyntheticScan syntheticScan(int beams, float step_deg, float phase_deg, float dropout,
                            std::uint32_t seed, float elevation_jitter_deg = 0.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> range(2.0f, 20.0f), u01(0.0f, 1.0f);
  std::uniform_real_distribution<float> jitter(-elevation_jitter_deg, elevation_jitter_deg);
  SyntheticScan s;
  const int steps = static_cast<int>(std::lround(360.0f / step_deg));
  for (int b = 0; b < beams; ++b)
    for (int k = 0; k < steps; ++k) {
      if (u01(rng) < dropout) continue;
      const float el = (-15.0f + 30.0f * b / (beams - 1) + jitter(rng)) * kDeg;
      const float az = (phase_deg + k * step_deg) * kDeg;
      const float r = range(rng);
      s.points.push_back(r * Point3f(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)));
      s.beam.push_back(b), s.step.push_back(k);
    }
  std::vector<std::size_t> order(s.points.size());
  std::iota(order.begin(), order.end(), 0u);
  std::shuffle(order.begin(), order.end(), rng);
  SyntheticScan out;
  for (const std::size_t i : order)
    out.points.push_back(s.points[i]), out.beam.push_back(s.beam[i]), out.step.push_back(s.step[i]);
  return out;
}

/// A person lying 4 m from the sensor and a box 0.6 m high beside it, on the floor.
sim::Scene personAndBox() {
  sim::Scene scene;
  scene.people.push_back({});
  scene.people.back().position = {4.0f, 1.0f};
  scene.boxes.push_back({Eigen::Vector3f(3.0f, -2.0f, 0.3f), Eigen::Vector3f(0.6f, 0.6f, 0.6f), 0.3f});
  return scene;
}

/// The image position (ring, column) of every point of the image.
std::vector<std::pair<int, int>> positions(const ScanImage& image, std::size_t points) {
  std::vector<std::pair<int, int>> at(points, {-1, -1});
  for (int r = 0; r < image.rings; ++r)
    for (int c = 0; c < image.columns; ++c)
      if (const auto i = image.at(r, c); i >= 0) at[static_cast<std::size_t>(i)] = {r, c};
  return at;
}

}  // namespace

TEST(OrganizeScan, RecoversBeamsAndColumnsOfAShuffledScan) {
  for (const float phase : {0.0f, 0.13f, 0.31f}) {
    const SyntheticScan s = syntheticScan(32, 0.4f, phase, 0.1f, 3);
    const ScanImage image = organizeScan(CloudView{s.points});
    ASSERT_EQ(image.rings, 32) << "phase " << phase;
    ASSERT_EQ(image.columns, 900);
    EXPECT_TRUE(image.wraps);
    const auto at = positions(image, s.points.size());
    // Every point has its own slot: its beam's ring (rings ordered by elevation) and its step's
    // column, up to one offset of the columns for the whole scan.
    const int offset = (at[0].second - s.step[0] + image.columns) % image.columns;
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      ASSERT_EQ(at[i].first, s.beam[i]) << "point " << i;
      ASSERT_EQ((at[i].second - s.step[i] + image.columns) % image.columns, offset) << "point " << i;
    }
  }
}

TEST(OrganizeScan, UsesTheDriversRingNumbersWhenElevationsBlur) {
  // 64 beams 0.48 deg apart, each return's elevation off by up to 0.3 deg (lasers off the
  // spin axis): the elevations no longer fall into 64 rings, the driver's numbers do. They
  // count down from the top here, as an Ouster's do.
  const SyntheticScan s = syntheticScan(64, 0.4f, 0.0f, 0.05f, 6, 0.3f);
  EXPECT_NE(organizeScan(CloudView{s.points}).rings, 64);
  std::vector<std::uint16_t> numbers;
  for (const int b : s.beam) numbers.push_back(static_cast<std::uint16_t>(100 + 2 * (63 - b)));
  CloudView cloud{s.points};
  cloud.rings = numbers;
  const ScanImage image = organizeScan(cloud);
  ASSERT_EQ(image.rings, 64);
  ASSERT_EQ(image.columns, 900);
  const auto at = positions(image, s.points.size());
  const int offset = (at[0].second - s.step[0] + image.columns) % image.columns;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    ASSERT_EQ(at[i].first, 63 - s.beam[i]) << "point " << i;
    ASSERT_EQ((at[i].second - s.step[i] + image.columns) % image.columns, offset) << "point " << i;
  }
}

TEST(OrganizeScan, ACloudWithoutRingsHasNoImage) {
  // A camera's cloud, unorganized: elevations cover an interval, not beams.
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> xy(-1.0f, 1.0f), z(2.0f, 4.0f);
  std::vector<Point3f> points;
  for (int i = 0; i < 20000; ++i) points.emplace_back(z(rng), xy(rng), xy(rng));
  EXPECT_EQ(organizeScan(CloudView{points}).rings, 0);
  EXPECT_EQ(organizeScan(CloudView{}).rings, 0);
}

TEST(OrganizeScan, AnOrganizedCloudIsItsOwnImage) {
  std::vector<Point3f> points(12, Point3f(1, 0, 0));
  points[5] = Point3f::Constant(std::nanf(""));
  const ScanImage image = organizeScan(CloudView{points, 4, 3});
  ASSERT_EQ(image.rings, 3);
  ASSERT_EQ(image.columns, 4);
  EXPECT_FALSE(image.wraps);
  EXPECT_EQ(image.at(1, 1), -1);
  EXPECT_EQ(image.at(2, 3), 11);
}

namespace {

/// A grid of `cols` x `rows` cells of 2 cm with its corner at the plane origin, nothing in it.
GridMap emptyGrid(int cols, int rows) {
  GridMap g;
  g.cols = cols, g.rows = rows;
  g.occupied.assign(static_cast<std::size_t>(cols) * rows, 0);
  g.free.assign(g.occupied.size(), 1);
  g.max_height.assign(g.occupied.size(), 0.0f);
  return g;
}

/// The floor z = 0 of a sensor frame with z up; the ground frame's (u, v) are then (x, y).
const Plane kFloor{Eigen::Vector3f::UnitZ(), 0.0f};

/// An organized 4-ring scan of a patch at 0.2 m (rings 0.3 m apart in x, returns 4 cm apart in
/// y, over x in [1.0, 1.9] and y in [0.4, 1.2]) filled into an empty grid, the returns within
/// max_range kept.
GridMap filledPatch(float max_range) {
  std::vector<Point3f> points;
  for (int ring = 0; ring < 4; ++ring)
    for (int k = 0; k <= 20; ++k) points.emplace_back(1.0f + 0.3f * ring, 0.4f + 0.04f * k, 0.2f);
  const CloudView cloud{points, 21, 4};
  return fillScanSurface(emptyGrid(150, 100), cloud, organizeScan(cloud), kFloor, GroundConfig{},
                         ProjectionConfig{}, ScanConfig{}, max_range);
}

}  // namespace

TEST(FillScanSurface, FillsTheCellsBetweenSparseRingsOnOneSurface) {
  // The filled cells are the patch's: x in [1.0, 1.9], y in [0.4, 1.2].
  const GridMap g = filledPatch(10.0f);
  int inside = 0, wrong = 0;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const Eigen::Vector2f p = g.cellCenter(static_cast<float>(c), static_cast<float>(r));
      const bool in = p.x() > 1.0f + 0.01f && p.x() < 1.9f - 0.01f && p.y() > 0.4f + 0.01f && p.y() < 1.2f - 0.01f;
      const bool out = p.x() < 1.0f - 0.03f || p.x() > 1.9f + 0.03f || p.y() < 0.4f - 0.03f || p.y() > 1.2f + 0.03f;
      const std::size_t i = g.index(c, r);
      if (in) {
        ++inside;
        EXPECT_TRUE(g.occupied[i]) << c << "," << r;
        EXPECT_FALSE(g.free[i]);
        EXPECT_NEAR(g.max_height[i], 0.2f, 1e-4f);
      }
      wrong += out && g.occupied[i];
    }
  EXPECT_GT(inside, 40 * 36);  // the cells whose centres are 1 cm or more inside
  EXPECT_EQ(wrong, 0);
}

TEST(FillScanSurface, FillsNothingBeyondMaxRange) {
  // The patch is 1.1-2.2 m from the sensor's foot; with max_range 1.6 m the fill keeps to the
  // returns the projection keeps.
  const GridMap g = filledPatch(1.6f);
  const Eigen::Vector2f foot = GroundFrame::fromPlane(kFloor).toPlane(Point3f::Zero());
  int near = 0, far = 0;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      if (!g.occupied[g.index(c, r)]) continue;
      const float d = (g.cellCenter(static_cast<float>(c), static_cast<float>(r)) - foot).norm();
      near += d < 1.5f;
      far += d > 1.6f + g.cell_size;
    }
  EXPECT_GT(near, 300);
  EXPECT_EQ(far, 0);
}

TEST(FillScanSurface, DoesNotBridgeGapsStepsOrTheFloor) {
  const auto filledBetween = [](const std::vector<float>& ring_x, const std::vector<float>& ring_h,
                                float column_gap) {
    std::vector<Point3f> points;
    for (std::size_t ring = 0; ring < ring_x.size(); ++ring)
      for (int k = 0; k < 10; ++k) points.emplace_back(ring_x[ring], 0.4f + column_gap * k, ring_h[ring]);
    const CloudView cloud{points, 10, static_cast<int>(ring_x.size())};
    const GridMap g = fillScanSurface(emptyGrid(200, 300), cloud, organizeScan(cloud), kFloor,
                                      GroundConfig{}, ProjectionConfig{}, ScanConfig{}, 10.0f);
    // Occupied cells strictly between the first two rings, away from the returns themselves.
    int n = 0;
    for (int r = 0; r < g.rows; ++r)
      for (int c = 0; c < g.cols; ++c) {
        const Eigen::Vector2f p = g.cellCenter(static_cast<float>(c), static_cast<float>(r));
        n += g.occupied[g.index(c, r)] && p.x() > ring_x[0] + 0.05f && p.x() < ring_x[1] - 0.05f;
      }
    return n;
  };
  const ScanConfig defaults;
  EXPECT_GT(filledBetween({1.0f, 1.5f}, {0.2f, 0.25f}, 0.04f), 100);   // one surface: filled
  EXPECT_EQ(filledBetween({1.0f, 1.0f + defaults.max_ring_gap + 0.1f}, {0.2f, 0.2f}, 0.04f), 0);
  EXPECT_EQ(filledBetween({1.0f, 1.5f}, {0.2f, 0.2f + defaults.max_step + 0.05f}, 0.04f), 0);
  EXPECT_EQ(filledBetween({1.0f, 1.5f}, {0.2f, 0.2f}, defaults.max_column_gap + 0.05f), 0);
  EXPECT_EQ(filledBetween({1.0f, 1.5f}, {0.2f, 0.0f}, 0.04f), 0);  // a body's edge to the floor
}

TEST(FillScanSurface, RestoresTheFootprintOfAFarPersonSeenByA64BeamLidar) {
  // A supine person 6.5 m from a 64-beam LiDAR: without the fill a few arcs of returns, with it
  // most of the body's footprint, and nothing filled off the body.
  sim::Scene scene;
  sim::Person person;
  person.pose = standardPoses().front();
  person.position = {6.5f, 0.0f};
  person.yaw = 0.4f;
  scene.people.push_back(person);
  sim::Mount mount;
  mount.height = 0.8f, mount.pitch_deg = 0.0f;
  const sim::Rendering scan = sim::renderLidar(scene, sim::LidarModel::os1_64(), mount, 5);
  const CloudView cloud{scan.points};
  const Plane floor{Eigen::Vector3f::UnitZ(), mount.height};  // level mount: the floor is z = -h

  DetectorConfig config;
  config.ground.up = {0, 0, 1};
  config.ground.noise_growth = 0.0f;
  const ProjectionResult projection =
      projectAboveGround(cloud, floor, config.ground, config.projection, config.grid.max_range);
  const GridMap sparse = buildGridMap(projection, config.grid);
  const GridMap filled = fillScanSurface(sparse, cloud, organizeScan(cloud), floor, config.ground,
                                         config.projection, config.scan, config.grid.max_range);

  // The body's footprint in the grid: the frame's (u, v) are the world's (x, y) for a level
  // LiDAR at the world origin.
  const sim::PlacedBody placed = sim::placeBody(person);
  const Footprint fp = rasterizeFootprint(placed.capsules, 0.02f);
  const auto onBody = [&](const Eigen::Vector2f& p, float margin) {
    for (int r = 0; r < fp.rows; ++r)
      for (int c = 0; c < fp.cols; ++c)
        if (fp.height[static_cast<std::size_t>(r) * fp.cols + c] > 0.0f &&
            (fp.lo + Eigen::Vector2f((c + 0.5f) * fp.cell, (r + 0.5f) * fp.cell) - p).norm() <= margin + 0.015f)
          return true;
    return false;
  };
  int sparse_on = 0, filled_on = 0, filled_off = 0;
  for (int r = 0; r < filled.rows; ++r)
    for (int c = 0; c < filled.cols; ++c) {
      const std::size_t i = filled.index(c, r);
      if (!filled.occupied[i]) continue;
      const Eigen::Vector2f p = filled.cellCenter(static_cast<float>(c), static_cast<float>(r));
      if ((p - placed.center).norm() > 1.5f) continue;
      if (onBody(p, 0.0f)) {
        ++filled_on;
        sparse_on += sparse.occupied[i];
      } else {
        filled_off += !onBody(p, 0.06f);
      }
    }
  // The sensor sees the near half of the body; the fill covers most of it.
  EXPECT_GT(filled_on, 3 * sparse_on);
  EXPECT_GT(filled_on, fp.area() / 3);
  EXPECT_LT(filled_off, filled_on / 20);

  // And the detector finds the person only with the fill.
  config.scan.fill_surface = true;
  const DetectionResult with = Detector(config).detect(cloud);
  // The beams that hit something (those above the horizon see no ceiling here).
  EXPECT_GT(with.scan_rings, 16);
  EXPECT_LE(with.scan_rings, 64);
  ASSERT_EQ(with.casualties.size(), 1u);
  EXPECT_LT((with.casualties[0].center.head<2>() - placed.center).norm(), 0.3f);
  config.scan.fill_surface = false;
  EXPECT_TRUE(Detector(config).detect(cloud).casualties.empty());
}

TEST(OrganizeScan, TheRenderersRingFieldGivesTheImageTheElevationsGive) {
  // A simulated 16-beam scan whose model lists its beams out of elevation order (-15, -5, 5,
  // 15, -7, 3, ... deg, as a sensor's firing order interleaves them): the renderer numbers them
  // by elevation, as a driver's ring field does, so the image from the ring field is the image
  // the elevations give (an oracle that knows nothing of the numbers), return for return.
  sim::LidarModel model = sim::LidarModel::vlp16();
  model.elevations_deg.clear();
  for (int k = 0; k < 16; ++k) model.elevations_deg.push_back(-15.0f + 2.0f * static_cast<float>(k * 5 % 16));
  const sim::Scene scene = personAndBox();
  sim::Mount mount;
  mount.height = 0.8f, mount.pitch_deg = 0.0f;
  const sim::Rendering scan = sim::renderLidar(scene, model, mount, 2);
  ASSERT_EQ(scan.rings.size(), scan.points.size());
  CloudView with_rings{scan.points};
  with_rings.rings = scan.rings;
  const ScanImage by_field = organizeScan(with_rings);
  const ScanImage by_elevation = organizeScan(CloudView{scan.points});
  ASSERT_EQ(by_elevation.rings, 8);  // the beams below the horizon (no ceiling: those above see nothing)
  ASSERT_EQ(by_field.rings, by_elevation.rings);
  ASSERT_EQ(by_field.columns, by_elevation.columns);
  EXPECT_EQ(by_field.index, by_elevation.index);
  // Ring 0 is the lowest beam: its returns are the nearest floor.
  const auto at = positions(by_field, scan.points.size());
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const float el = std::atan2(scan.points[i].z(), scan.points[i].head<2>().norm()) / kDeg;
    ASSERT_NEAR(el, -15.0f + 2.0f * at[i].first, 0.5f) << "return " << i;
  }
}

TEST(FillScanSurface, TheDetectorsFillFromTheObstacleBitsIsTheFillOfTheProjection) {
  // The detector fills the scan's surface from the rasterization's obstacle bits, passing the
  // floor's returns over: its grid must be the public fill of the staged projection's grid,
  // cell for cell, on scans of three sensors (a person, a box and the floor; a tilted mount).
  const sim::Scene scene = personAndBox();
  sim::Mount mount;
  mount.height = 0.8f, mount.pitch_deg = 4.0f;
  for (const sim::LidarModel& model : {sim::LidarModel::vlp16(), sim::LidarModel::os1_64(),
                                       sim::LidarModel::uniform(128, -22.5f, 22.5f, 0.35f)}) {
    const sim::Rendering scan = sim::renderLidar(scene, model, mount, 3);
    const CloudView cloud{scan.points};
    DetectorConfig config;
    config.ground.up = {0, 0, 1};
    config.ground.noise_growth = 0.0f;
    config.scan.fill_surface = true;
    const DetectionResult r = Detector(config).detect(cloud);
    ASSERT_TRUE(r.ground.found);
    ASSERT_GT(r.scan_rings, 8);
    const Plane& plane = r.ground.plane;
    const GridMap staged = buildGridMap(
        projectAboveGround(cloud, plane, config.ground, config.projection, config.grid.max_range), config.grid);
    const GridMap filled = fillScanSurface(staged, cloud, organizeScan(cloud), plane, config.ground,
                                           config.projection, config.scan, config.grid.max_range);
    ASSERT_EQ(r.grid.cols, filled.cols);
    ASSERT_EQ(r.grid.rows, filled.rows);
    EXPECT_GT(filled.occupiedCount(), staged.occupiedCount() + 100);  // the fill filled
    EXPECT_EQ(r.grid.occupied, filled.occupied);
    EXPECT_EQ(r.grid.free, filled.free);
    EXPECT_EQ(r.grid.max_height, filled.max_height);
  }
}
