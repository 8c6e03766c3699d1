// Orthogonal projection (Eq. (3)-(8)) against the definition: on the plane, moved along the
// normal; and the height band of the removal.
#include <gtest/gtest.h>

#include <random>

#include "gppc/projection.hpp"

using namespace gppc;

TEST(ProjectOntoPlane, LandsOnThePlaneMovedAlongTheNormal) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  for (int k = 0; k < 50; ++k) {
    const Plane plane{Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized(), u(rng)};
    const Point3f p(u(rng), u(rng), u(rng));
    const Point3f q = projectOntoPlane(p, plane);
    EXPECT_LT(std::abs(plane.signedDistance(q)), 1e-5f);
    // p - q is parallel to the normal, and as long as p's distance from the plane.
    EXPECT_LT((p - q).cross(plane.normal).norm(), 1e-5f);
    EXPECT_NEAR((p - q).norm(), std::abs(plane.signedDistance(p)), 1e-5f);
  }
}

TEST(GroundFrame, AxesAreRightHandedOnThePlane) {
  const Plane plane{Eigen::Vector3f(0.1f, -0.95f, -0.3f).normalized(), 1.1f};
  const GroundFrame f = GroundFrame::fromPlane(plane);
  EXPECT_NEAR(f.axis_u.dot(plane.normal), 0.0f, 1e-6f);
  EXPECT_NEAR(f.axis_v.dot(plane.normal), 0.0f, 1e-6f);
  EXPECT_NEAR(f.axis_u.cross(f.axis_v).dot(plane.normal), 1.0f, 1e-5f);
  EXPECT_LT(std::abs(plane.signedDistance(f.origin)), 1e-6f);
  // Optical frame: u is the camera's right, v its forward.
  EXPECT_GT(f.axis_u.x(), 0.9f);
  EXPECT_GT(f.axis_v.z(), 0.9f);
  const Point3f p(0.3f, 0.2f, 2.0f);
  EXPECT_LT((f.toSensor(f.toPlane(p), plane.signedDistance(p)) - p).norm(), 1e-5f);
}

TEST(ProjectAboveGround, KeepsTheHeightBandAndCountsTheFloor) {
  const Plane floor{Eigen::Vector3f(0, -1, 0), 1.0f};  // y = 1 is the floor
  GroundConfig ground;
  ground.noise_growth = 0.0f;  // a fixed 2 cm band
  ProjectionConfig band;
  const std::vector<Point3f> cloud = {
      {0, 1.0f, 2},     // floor
      {0, 1.01f, 2},    // floor, 1 cm under
      {0, 0.9f, 2},     // 10 cm up: kept
      {0, 0.5f, 2},     // 50 cm up: kept
      {0, 0.2f, 2},     // 80 cm up: above the band
      {0, 1.2f, 2},     // 20 cm under the floor
      {0, 0.975f, 2},   // 2.5 cm: above the ground band, below min_height
      {0, 0.9f, 20},    // beyond max_range
  };
  const ProjectionResult r = projectAboveGround({cloud}, floor, ground, band, 10.0f);
  EXPECT_EQ(r.ground_inliers, 2);
  ASSERT_EQ(r.above.size(), 2u);
  EXPECT_NEAR(r.above[0].h, 0.1f, 1e-5f);
  EXPECT_NEAR(r.above[1].h, 0.5f, 1e-5f);
  EXPECT_EQ(r.out_of_band, 1);
  EXPECT_EQ(r.below, 1);
}

TEST(ProjectAboveGround, BandGrowsWithRangeForNoisyDepth) {
  const Plane floor{Eigen::Vector3f(0, -1, 0), 1.0f};
  GroundConfig ground;  // t(r) = 0.02 + 0.003 r^2: 5 cm at ~3.16 m
  const std::vector<Point3f> cloud = {{0, 0.96f, 1.0f}, {0, 0.96f, 3.2f}};  // 4 cm up
  const ProjectionResult r = projectAboveGround({cloud}, floor, ground, ProjectionConfig{}, 10.0f);
  EXPECT_EQ(r.above.size(), 1u);  // near: an obstacle; far: floor noise
  EXPECT_EQ(r.ground_inliers, 1);
}

TEST(ProjectAboveGround, AReusedResultHoldsOnlyTheLastCloud) {
  // A robot's loop passes the same result every frame: nothing of the previous frame stays.
  const Plane floor{Eigen::Vector3f(0, -1, 0), 1.0f};
  GroundConfig ground;
  ground.noise_growth = 0.0f;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> x(-2.0f, 2.0f), y(0.2f, 1.3f), z(0.5f, 5.0f);
  const auto cloudOf = [&](int n) {
    std::vector<Point3f> c;
    for (int i = 0; i < n; ++i) c.emplace_back(x(rng), y(rng), z(rng));
    return c;
  };
  const std::vector<Point3f> big = cloudOf(5000), small = cloudOf(300);
  ProjectionResult reused;
  projectAboveGround({big}, floor, ground, ProjectionConfig{}, 10.0f, reused);
  projectAboveGround({small}, floor, ground, ProjectionConfig{}, 10.0f, reused);
  const ProjectionResult fresh = projectAboveGround({small}, floor, ground, ProjectionConfig{}, 10.0f);
  ASSERT_GT(fresh.above.size(), 10u);
  ASSERT_GT(fresh.floor.size(), 5u);
  ASSERT_EQ(reused.above.size(), fresh.above.size());
  ASSERT_EQ(reused.floor.size(), fresh.floor.size());
  for (std::size_t i = 0; i < fresh.above.size(); ++i) {
    EXPECT_EQ(reused.above[i].u, fresh.above[i].u);
    EXPECT_EQ(reused.above[i].h, fresh.above[i].h);
  }
  EXPECT_EQ(reused.ground_inliers, fresh.ground_inliers);
  EXPECT_EQ(reused.below, fresh.below);
  EXPECT_EQ(reused.out_of_band, fresh.out_of_band);
}
