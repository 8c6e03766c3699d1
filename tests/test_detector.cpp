// The whole pipeline on rendered scenes with known truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "gppc/detector.hpp"
#include "gppc/sim/generate.hpp"
#include "ground_estimate.hpp"
#include "cpu_features.hpp"

using namespace gppc;

namespace {

float axisErrorDeg(const Point3f& h1, const Point3f& f1, const Point3f& h2, const Point3f& f2) {
  const float c = std::abs((h1 - f1).normalized().dot((h2 - f2).normalized()));
  return std::acos(std::min(1.0f, c)) * 180.0f / float(M_PI);
}

}  // namespace

TEST(Detector, FindsThePaperSixteenScenesWithTheirHeads) {
  const Detector detector;
  int head_right = 0;
  std::vector<float> centre_errors, length_errors;
  for (int i = 0; i < 16; ++i) {
    const sim::Sample s = sim::generateScene("paper16", i, /*seed=*/424242);
    const DetectionResult r = detector.detect({s.cloud.points, s.cloud.width, s.cloud.height});
    ASSERT_TRUE(r.ground.found) << i;
    // Ground plane against the rendered floor.
    const float angle = std::acos(std::min(1.0f, r.ground.plane.normal.dot(s.truth.floor.normal))) * 180.0f / float(M_PI);
    EXPECT_LT(angle, 1.0f) << i;
    EXPECT_NEAR(r.ground.plane.offset, s.truth.floor.offset, 0.02f) << i;
    ASSERT_EQ(r.casualties.size(), 1u) << "scene " << i;
    const auto& c = r.casualties[0];
    const auto& gt = s.truth.people[0];
    centre_errors.push_back((c.center - gt.center).norm());
    length_errors.push_back(std::abs(c.length - gt.length));
    EXPECT_LT(centre_errors.back(), 0.2f) << i;
    EXPECT_LT(axisErrorDeg(c.head, c.feet, gt.head, gt.feet), 10.0f) << i;
    head_right += (c.head - c.feet).dot(gt.head - gt.feet) > 0;
    // Outputs lie on the floor.
    EXPECT_LT(std::abs(r.ground.plane.signedDistance(c.head)), 1e-4f);
  }
  EXPECT_GE(head_right, 15);
  // The bar is on the median centre error (what `gppc eval` reports).
  std::sort(centre_errors.begin(), centre_errors.end());
  std::sort(length_errors.begin(), length_errors.end());
  EXPECT_LT(centre_errors[8], 0.10f);
  EXPECT_LT(length_errors[8], 0.2f);  // the bank's statures are 1.62 and 1.85 m, the dummy 1.75
}

TEST(Detector, NoPersonNoDetection) {
  const Detector detector;
  int false_alarms = 0;
  for (int i = 0; i < 6; ++i) {
    const sim::Sample s = sim::generateScene("negatives", i, 99);
    const DetectionResult r = detector.detect({s.cloud.points, s.cloud.width, s.cloud.height});
    EXPECT_TRUE(r.ground.found) << i;
    false_alarms += static_cast<int>(r.casualties.size());
  }
  EXPECT_LE(false_alarms, 1);
}

TEST(Detector, SameInputSameOutput) {
  const Detector detector;
  const sim::Sample s = sim::generateScene("random", 3, 17);
  const CloudView view{s.cloud.points, s.cloud.width, s.cloud.height};
  const auto a = detector.detect(view), b = detector.detect(view);
  ASSERT_EQ(a.casualties.size(), b.casualties.size());
  EXPECT_EQ(a.ground.plane.normal, b.ground.plane.normal);
  for (std::size_t i = 0; i < a.casualties.size(); ++i) EXPECT_EQ(a.casualties[i].center, b.casualties[i].center);
}

TEST(Detector, TheAvx2KernelsGiveTheBaselineResults) {
  // compute.avx2 chooses how the work is done, never what comes out: every field of every
  // detection and the plane the same, to the bit, on camera frames and a LiDAR scan.
  if (!detail::avx2Available()) GTEST_SKIP() << "no AVX2 on this CPU (or build): only the baseline kernels run";
  DetectorConfig wide, base;
  base.compute.avx2 = false;
  DetectorConfig lidar;
  lidar.ground.up = {0, 0, 1}, lidar.ground.noise_growth = 0, lidar.scan.fill_surface = true;
  DetectorConfig lidar_base = lidar;
  lidar_base.compute.avx2 = false;
  const Detector a(wide), b(base), la(lidar), lb(lidar_base);
  int people = 0;
  for (const char* protocol : {"paper16", "random", "negatives", "lidar"}) {
    for (int i = 0; i < 3; ++i) {
      SCOPED_TRACE(std::string(protocol) + " " + std::to_string(i));
      const sim::Sample s = sim::generateScene(protocol, i, 6060);
      const CloudView view{s.cloud.points, s.cloud.width, s.cloud.height};
      const bool is_lidar = std::string(protocol) == "lidar";
      const DetectionResult x = (is_lidar ? la : a).detect(view), y = (is_lidar ? lb : b).detect(view);
      EXPECT_EQ(x.ground.plane.normal, y.ground.plane.normal);
      EXPECT_EQ(x.ground.plane.offset, y.ground.plane.offset);
      EXPECT_EQ(x.ground_inliers, y.ground_inliers);
      EXPECT_EQ(x.grid.occupied, y.grid.occupied);
      EXPECT_EQ(x.grid.free, y.grid.free);
      EXPECT_EQ(x.grid.max_height, y.grid.max_height);
      ASSERT_EQ(x.casualties.size(), y.casualties.size());
      for (std::size_t k = 0; k < x.casualties.size(); ++k) {
        EXPECT_EQ(x.casualties[k].score, y.casualties[k].score);
        EXPECT_EQ(x.casualties[k].center, y.casualties[k].center);
        EXPECT_EQ(x.casualties[k].head, y.casualties[k].head);
        EXPECT_EQ(x.casualties[k].feet, y.casualties[k].feet);
      }
      people += static_cast<int>(x.casualties.size());
    }
  }
  EXPECT_GE(people, 7);  // the scenes hold people to compare, not only empty results
}

TEST(Detector, RejectsAbsurdConfig) {
  DetectorConfig c;
  c.grid.cell_size = -1.0f;
  EXPECT_THROW(Detector{c}, InvalidArgument);
  c = {};
  c.ground.probability = 1.5f;
  EXPECT_THROW(Detector{c}, InvalidArgument);
  c = {};
  c.ground.up = {0, 0, 0};
  EXPECT_THROW(Detector{c}, InvalidArgument);
  for (const int steps : {-1, 9}) {
    c = {};
    c.match.refine_angle_steps = steps;
    EXPECT_THROW(Detector{c}, InvalidArgument) << steps;
  }
  for (const float turn : {-1.0f, 91.0f, std::numeric_limits<float>::quiet_NaN()}) {
    c = {};
    c.match.coarse_turn_deg = turn;
    EXPECT_THROW(Detector{c}, InvalidArgument) << turn;
  }
  c = {};
  c.match.coarse_turn_first_deg = c.match.coarse_turn_deg + 1.0f;  // past the whole turn
  EXPECT_THROW(Detector{c}, InvalidArgument);
  c.match.coarse_turn_first_deg = -1.0f;
  EXPECT_THROW(Detector{c}, InvalidArgument);
}

TEST(Detector, TheTwoRoundCoarseSearchKeepsTheWholeSearchsDetections) {
  // The coarse search turns every template up to match.coarse_turn_first_deg (15) from a
  // region's axis, and only the four best on to coarse_turn_deg (25): an approximation of
  // turning every template the whole way, checked against it. In scenes 57, 105 and 296 of
  // seed 5000 the whole search's best template lies past 15 deg: without the second round their
  // detections change (best scores 0.584 -> 0.559, 0.605 -> 0.583, 0.657 -> 0.668); with it
  // they are the whole search's to the bit. Of that seed's first 500 random scenes 3 changed.
  DetectorConfig whole;
  whole.match.coarse_turn_first_deg = whole.match.coarse_turn_deg;
  const Detector two_rounds, every_template(whole);
  ASSERT_LT(two_rounds.config().match.coarse_turn_first_deg, two_rounds.config().match.coarse_turn_deg);
  const auto same = [](const DetectionResult& x, const DetectionResult& y) {
    if (x.casualties.size() != y.casualties.size()) return false;
    for (std::size_t k = 0; k < x.casualties.size(); ++k) {
      const Casualty &a = x.casualties[k], &b = y.casualties[k];
      if (a.score != b.score || a.center != b.center || a.head != b.head || a.feet != b.feet || a.pose != b.pose)
        return false;
    }
    return true;
  };
  const auto compare = [&](int i, int& people) {
    const sim::Sample s = sim::generateScene("random", i, 5000);
    const CloudView view{s.cloud.points, s.cloud.width, s.cloud.height};
    const DetectionResult x = two_rounds.detect(view), y = every_template.detect(view);
    people += static_cast<int>(y.casualties.size());
    return same(x, y);
  };
  int people = 0;
  for (const int i : {57, 105, 296}) EXPECT_TRUE(compare(i, people)) << "scene " << i;
  int changed = 0;
  for (int i = 0; i < 12; ++i) changed += !compare(i, people);
  EXPECT_LE(changed, 1);
  EXPECT_GE(people, 15);  // scenes with people to compare, not empty results
}

TEST(Detector, EmptyCloudIsNoGroundNotACrash) {
  const DetectionResult r = detect({});
  EXPECT_FALSE(r.ground.found);
  EXPECT_TRUE(r.casualties.empty());
}

TEST(Detector, CountsTheFinitePointsAsTheGroundStageDoes) {
  // The detector's ground stage stops counting the cloud's finite points once the plane does not
  // depend on the count, and takes the whole count from the rasterization's pass: the result must
  // be estimateGroundPlane()'s, field for field, with points NaN or infinite in one coordinate.
  const Detector detector;
  const auto same = [&](const std::vector<Point3f>& points, int width, int height, const char* what) {
    const CloudView view{points, width, height};
    const GroundResult exact = estimateGroundPlane(view, detector.config().ground);
    const DetectionResult r = detector.detect(view);
    EXPECT_EQ(r.ground.found, exact.found) << what;
    EXPECT_EQ(r.ground.valid_points, exact.valid_points) << what;
    EXPECT_EQ(r.ground.sampled_points, exact.sampled_points) << what;
    EXPECT_EQ(r.ground.sampled_inliers, exact.sampled_inliers) << what;
    EXPECT_EQ(r.ground.iterations, exact.iterations) << what;
    EXPECT_EQ(r.ground.candidates, exact.candidates) << what;
    EXPECT_EQ(r.ground.reason, exact.reason) << what;
    if (exact.found) {
      EXPECT_EQ(r.ground.plane.normal, exact.plane.normal) << what;
      EXPECT_EQ(r.ground.plane.offset, exact.plane.offset) << what;
    }
    return exact.valid_points;
  };
  const sim::Sample s = sim::generateScene("paper16", 2, 4242);
  std::vector<Point3f> dense = s.cloud.points;
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < dense.size(); i += 97) dense[i].x() = inf;
  for (std::size_t i = 5; i < dense.size(); i += 89) dense[i].y() = nan;
  for (std::size_t i = 7; i < dense.size(); i += 83) dense[i] = Point3f::Constant(nan);
  const auto finite = [](const std::vector<Point3f>& points) {  // the oracle, point by point
    return static_cast<int>(std::count_if(points.begin(), points.end(), [](const Point3f& p) { return p.allFinite(); }));
  };
  const int dense_count = same(dense, s.cloud.width, s.cloud.height, "dense");
  EXPECT_EQ(dense_count, finite(dense));
  // ... and its ground stage stopped counting (past min_ground_points / min_ground_fraction).
  EXPECT_FALSE(detail::estimateGround({dense, s.cloud.width, s.cloud.height}, detector.config().ground, false).finite_counted);
  // Sparse: fewer finite points than the support's absolute term needs, counted whole.
  std::vector<Point3f> sparse = s.cloud.points;
  for (std::size_t i = 0; i < sparse.size(); ++i)
    if (i % 40 != 0) sparse[i].z() = nan;
  const int sparse_count = same(sparse, s.cloud.width, s.cloud.height, "sparse");
  EXPECT_EQ(sparse_count, finite(sparse));
  EXPECT_LT(sparse_count, 10000);
  EXPECT_TRUE(detail::estimateGround({sparse, s.cloud.width, s.cloud.height}, detector.config().ground, false).finite_counted);
  // No floor (a wall facing the camera): the count is whole in the result without a plane.
  std::vector<Point3f> wall;
  for (int v = 0; v < 300; ++v)
    for (int u = 0; u < 200; ++u) wall.emplace_back(0.01f * u - 1.0f, 0.01f * v - 1.5f, u % 31 ? 3.0f : nan);
  EXPECT_EQ(same(wall, 200, 300, "wall"), 60000 - 300 * 7);
}
