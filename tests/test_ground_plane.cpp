// RANSAC ground plane against known planes: the paper's Eq. (2), recovery with outliers, the
// tilt bound and the floor-below-table rule, determinism, and clouds with no floor.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <random>

#include "gppc/ground_plane.hpp"
#include "plane_sides.hpp"
#include "point_stats.hpp"

using namespace gppc;

namespace {

float angleDeg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0f, 1.0f)) * 180.0f / float(M_PI);
}

/// Points on the plane n.p + d = 0 with Gaussian noise, plus uniform outliers in a box.
std::vector<Point3f> noisyPlane(const Plane& plane, int inliers, int outliers, float sigma,
                                unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  std::normal_distribution<float> noise(0.0f, sigma);
  const Eigen::Vector3f n = plane.normal;
  const Eigen::Vector3f a = n.unitOrthogonal(), b = n.cross(a);
  const Eigen::Vector3f origin = -plane.offset * n;
  std::vector<Point3f> pts;
  for (int i = 0; i < inliers; ++i) pts.push_back(origin + u(rng) * a + u(rng) * b + noise(rng) * n);
  for (int i = 0; i < outliers; ++i) pts.push_back(Point3f(u(rng), u(rng), u(rng) + 1.0f));
  return pts;
}

}  // namespace

TEST(RansacIterationCount, FollowsEquationTwo) {
  // N = log(1 - p) / log(1 - u^3), rounded up.
  EXPECT_EQ(ransacIterationCount(0.99, 0.5, 3, 100000), 35);   // 34.5
  EXPECT_EQ(ransacIterationCount(0.99, 0.4, 3, 100000), 70);   // 69.6
  EXPECT_EQ(ransacIterationCount(0.99, 0.1, 3, 100000), 4603); // 4602.9
  EXPECT_EQ(ransacIterationCount(0.99, 0.1, 3, 1000), 1000);   // capped
  EXPECT_EQ(ransacIterationCount(0.99, 0.0, 3, 500), 500);
  EXPECT_EQ(ransacIterationCount(0.99, 1.0, 3, 500), 1);
}

TEST(PlaneThroughPoints, OrientsNormalTowardTheOrigin) {
  const auto p = planeThroughPoints({0, 1, 0}, {1, 1, 0}, {0, 1, 1});
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->normal.y(), -1.0f, 1e-6f);  // the origin is at y = 0, above y = 1
  EXPECT_NEAR(p->offset, 1.0f, 1e-6f);
  EXPECT_FALSE(planeThroughPoints({0, 1, 0}, {1, 1, 0}, {2, 1, 0}));  // collinear
}

TEST(RansacPlane, RecoversKnownPlaneWithSixtyPercentOutliers) {
  const Plane truth{Eigen::Vector3f(0.05f, -0.99f, 0.1f).normalized(), 1.2f};
  const auto pts = noisyPlane(truth, 4000, 6000, 0.005f, 3);
  RansacOptions options;
  options.threshold = 0.02f;
  options.seed = 11;
  const RansacResult r = ransacPlane(pts, options);
  ASSERT_TRUE(r.found);
  EXPECT_LT(angleDeg(r.plane.normal, truth.normal), 1.0f);
  EXPECT_NEAR(r.plane.offset, truth.offset, 0.01f);
  EXPECT_GE(r.inliers, 3800);
  // The loop runs the N of Eq. (2) for the best hypothesis' inlier share u (or until just
  // after that hypothesis was drawn, if later).
  const double u = static_cast<double>(r.hypothesis_inliers) / pts.size();
  EXPECT_GT(u, 0.36);
  EXPECT_EQ(r.required_iterations, ransacIterationCount(0.99, u, 3, options.max_iterations));
  EXPECT_GE(r.iterations, r.required_iterations);
  EXPECT_LE(r.iterations, 3 * r.required_iterations);
}

TEST(RansacPlane, CountsTheInliersOfTheScalarTest) {
  // The inliers are counted four points at a time; the count must be the scalar test's,
  // |signedDistance| < t + g r^2, point by point: on a tilted plane with a band that grows with
  // range, 1003 points (three in the last, partial block) and a NaN among them.
  const Plane truth{Eigen::Vector3f(0.1f, -0.97f, 0.2f).normalized(), 1.4f};
  auto pts = noisyPlane(truth, 700, 302, 0.01f, 8);
  pts.push_back(Point3f(std::nanf(""), 0.0f, 1.0f));
  RansacOptions options;
  options.threshold = 0.015f;
  options.threshold_growth = 0.004f;
  options.seed = 5;
  const RansacResult r = ransacPlane(pts, options);
  ASSERT_TRUE(r.found);
  int scalar = 0;
  for (const Point3f& p : pts)
    scalar += std::abs(r.plane.signedDistance(p)) < options.threshold + options.threshold_growth * p.squaredNorm();
  EXPECT_EQ(r.inliers, scalar);
  EXPECT_GT(r.inliers, 600);
}

TEST(RansacPlane, SameSeedSamePlane) {
  const Plane truth{Eigen::Vector3f(0, -1, 0), 1.0f};
  const auto pts = noisyPlane(truth, 1000, 1000, 0.01f, 5);
  RansacOptions options;
  options.seed = 99;
  const auto a = ransacPlane(pts, options), b = ransacPlane(pts, options);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.plane.normal, b.plane.normal);
}

TEST(RansacPlane, TiltBoundRejectsAWallThatHoldsMorePoints) {
  // A wall (normal along -z toward the sensor) with twice the points of the floor.
  auto floor = noisyPlane({Eigen::Vector3f(0, -1, 0), 1.0f}, 1500, 0, 0.005f, 1);
  const auto wall = noisyPlane({Eigen::Vector3f(0, 0, -1), 3.0f}, 3000, 0, 0.005f, 2);
  floor.insert(floor.end(), wall.begin(), wall.end());
  RansacOptions options;
  options.up = Eigen::Vector3f(0, -1, 0);
  options.max_tilt_deg = 65.0f;
  const auto r = ransacPlane(floor, options);
  ASSERT_TRUE(r.found);
  EXPECT_LT(angleDeg(r.plane.normal, {0, -1, 0}), 1.0f);
  EXPECT_NEAR(r.plane.offset, 1.0f, 0.01f);
}

TEST(EstimateGroundPlane, FloorUnderATableThatHoldsMorePoints) {
  // Floor 1.2 m below the sensor, a table top 0.75 m above the floor with more points.
  std::vector<Point3f> cloud = noisyPlane({Eigen::Vector3f(0, -1, 0), 1.2f}, 6000, 0, 0.004f, 1);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-0.8f, 0.8f);
  for (int i = 0; i < 12000; ++i) cloud.push_back({u(rng), 0.45f, 2.0f + u(rng)});
  GroundConfig config;
  const GroundResult g = estimateGroundPlane({cloud}, config);
  ASSERT_TRUE(g.found) << g.reason;
  EXPECT_LT(angleDeg(g.plane.normal, {0, -1, 0}), 1.0f);
  EXPECT_NEAR(g.plane.offset, 1.2f, 0.01f);
  EXPECT_GE(g.candidates, 2);
}

TEST(EstimateGroundPlane, AllNanCloudHasNoGround) {
  const std::vector<Point3f> cloud(1000, Point3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  const GroundResult g = estimateGroundPlane({cloud}, GroundConfig{});
  EXPECT_FALSE(g.found);
  EXPECT_EQ(g.valid_points, 0);
  EXPECT_FALSE(g.reason.empty());
}

TEST(EstimateGroundPlane, WallOnlyCloudHasNoGround) {
  const auto wall = noisyPlane({Eigen::Vector3f(0, 0, -1), 2.5f}, 20000, 0, 0.004f, 8);
  const GroundResult g = estimateGroundPlane({wall}, GroundConfig{});
  EXPECT_FALSE(g.found);
  EXPECT_NE(g.reason.find("tilt"), std::string::npos);
}

TEST(EstimateGroundPlane, EmptyCloudHasNoGround) {
  const GroundResult g = estimateGroundPlane({}, GroundConfig{});
  EXPECT_FALSE(g.found);
}

TEST(EstimateGroundPlane, SubsampleAgreesWithScoringEveryPoint) {
  // The fast path scores hypotheses on a 4096-point subsample and refits on 10000 points; the
  // exact computation uses every finite point for both. A cluttered VGA scene, noise and all.
  std::vector<Point3f> cloud;
  {
    // A floor 1 m below a camera pitched 35 deg down, with boxes on it (optical frame).
    std::mt19937 rng(12);
    std::uniform_real_distribution<float> u(-2.0f, 2.0f), d(0.5f, 4.0f);
    std::normal_distribution<float> noise(0.0f, 0.006f);
    const float pitch = 35.0f * float(M_PI) / 180.0f;
    const Eigen::Vector3f n(0.0f, -std::cos(pitch), -std::sin(pitch));  // floor normal toward sensor
    const Eigen::Vector3f a = Eigen::Vector3f::UnitX(), b = n.cross(a);
    for (int i = 0; i < 60000; ++i) cloud.push_back(-1.0f * n + u(rng) * a + d(rng) * b + noise(rng) * n);
    for (int i = 0; i < 30000; ++i) {  // box tops 0.3 m up
      const float x = 0.3f * u(rng), y = 1.5f + 0.2f * u(rng);
      cloud.push_back(-0.7f * n + x * a + y * b + noise(rng) * n);
    }
  }
  GroundConfig fast;
  GroundConfig exact = fast;
  exact.sample_size = exact.refit_size = static_cast<int>(cloud.size());
  const GroundResult f = estimateGroundPlane({cloud}, fast);
  const GroundResult e = estimateGroundPlane({cloud}, exact);
  ASSERT_TRUE(f.found && e.found);
  EXPECT_LT(angleDeg(f.plane.normal, e.plane.normal), 0.5f);
  EXPECT_NEAR(f.plane.offset, e.plane.offset, 0.01f);
  EXPECT_NEAR(e.plane.offset, 1.0f, 0.01f);
}

// The ground stage's refits sum their inliers in one pass about a fixed origin (Moments3); the
// oracle is the two-pass mean and scatter. A floor 3 mm thick seen 4-12 m away, the sums taken
// about a point 10 m from the points' centre: the smallest eigenvalue, the floor's thickness
// that decides its normal, must agree to 1e-6 of itself.
TEST(Moments3, OnePassSumsAgreeWithTheTwoPassScatter) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> along(4.0f, 12.0f), across(-3.0f, 3.0f);
  std::normal_distribution<float> thickness(0.0f, 0.003f);
  std::vector<Point3f> pts;
  for (int i = 0; i < 20000; ++i) pts.emplace_back(across(rng), -0.8f + thickness(rng), along(rng));
  detail::Moments3 sums(Eigen::Vector3d(0.0, -0.8, 2.0));
  for (const auto& p : pts) sums.add(p);
  const auto [mean, scatter] = sums.meanAndScatter();
  const auto [mean2, scatter2] = detail::meanAndScatter(pts);
  ASSERT_EQ(sums.count(), pts.size());
  EXPECT_LT((mean - mean2).norm(), 1e-9);
  EXPECT_LT((scatter - scatter2).norm(), 1e-9 * scatter2.norm());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> a(scatter), b(scatter2);
  EXPECT_NEAR(a.eigenvalues()(0), b.eigenvalues()(0), 1e-6 * b.eigenvalues()(0));
  EXPECT_GT(std::abs(a.eigenvectors().col(0).dot(b.eigenvectors().col(0))), 1.0 - 1e-12);
}

// The ground stage tests its sample against each candidate plane four points at a time
// (detail::forEachPointWhere); the oracle is the scalar test, Plane::signedDistance and
// groundBand point by point. 20,003 points on the edges of the band, of the band doubled and of
// three bands under the plane (each an edge reached to within a rounding or two), over a tilted
// plane with a band that grows with range: the points visited must be the scalar test's, in
// order. A lane that summed the dot product in another order than Eigen's would visit others.
TEST(PlaneSides, FourAtATimeKeepTheScalarTestsPoints) {
  const Plane plane{Eigen::Vector3f(0.05f, -0.93f, -0.36f).normalized(), 1.05f};
  GroundConfig config;
  config.distance_threshold = 0.02f;
  config.noise_growth = 0.002f;
  std::mt19937 rng(23);
  std::uniform_real_distribution<float> xz(-6.0f, 6.0f);
  std::uniform_int_distribution<int> edge(0, 3);
  std::uniform_real_distribution<float> nudge(-2e-6f, 2e-6f);
  std::vector<Point3f> pts;
  for (int i = 0; i < 20003; ++i) {
    // A point on the plane, then moved along the normal to the edge chosen (or anywhere).
    Point3f p(xz(rng), 0.0f, xz(rng));
    p.y() = -(plane.offset + plane.normal.x() * p.x() + plane.normal.z() * p.z()) / plane.normal.y();
    // The edge k bands off: h = k band(p + h n), solved by iterating (the band's slope is
    // small), then nudged by a few parts in a million.
    const float edges[] = {1.0f, -1.0f, 2.0f, -3.0f}, k = edges[edge(rng)];
    float h = 0.0f;
    for (int it = 0; it < 8; ++it) h = k * groundBand(config, p + plane.normal * h);
    pts.push_back(p + plane.normal * (h * (1.0f + nudge(rng))));
  }
  const auto visited = [&](auto test) {
    std::vector<std::size_t> out;
    detail::forEachPointWhere(pts, detail::HeightAndBand(plane, config), test, [&](std::size_t i) { out.push_back(i); });
    return out;
  };
  const auto scalar = [&](auto keep) {
    std::vector<std::size_t> out;
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (keep(plane.signedDistance(pts[i]), groundBand(config, pts[i]))) out.push_back(i);
    return out;
  };
  const auto within = visited(detail::kWithinBand);
  const auto beyond = visited(detail::kBeyondTwoBands);
  const auto under = visited(detail::kUnderThreeBands);
  EXPECT_EQ(within, scalar([](float h, float b) { return std::abs(h) < b; }));
  EXPECT_EQ(beyond, scalar([](float h, float b) { return !(std::abs(h) < 2.0f * b); }));
  EXPECT_EQ(under, scalar([](float h, float b) { return h < -3.0f * b; }));
  // The edges are close calls: about half of the points on each edge fall on either side.
  EXPECT_GT(within.size(), 3000u);
  EXPECT_LT(within.size(), 7000u);
  EXPECT_GT(beyond.size(), 3000u + 2500u);  // the band doubled's near-edge half, and the points 3 bands under
  EXPECT_GT(under.size(), 1500u);
  EXPECT_LT(under.size(), 3500u);
}
