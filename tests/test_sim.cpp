// The simulator's geometry and noise against what they should be.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "gppc/sim/generate.hpp"
#include "sim_checks.hpp"

using namespace gppc;
using namespace gppc::sim;

TEST(Sim, EveryPoseRestsOnTheFloor) {
  for (const BodyPose& pose : standardPoses()) {
    const PosedBody body = poseBody({1.75f, 1.0f}, pose);
    float lowest = 1e9f;
    for (const auto& c : body.capsules) {
      lowest = std::min({lowest, c.a.z() - c.radius, c.b.z() - c.radius});
      EXPECT_GE(c.a.z() - c.radius, -1e-4f) << pose.name;
      EXPECT_GE(c.b.z() - c.radius, -1e-4f) << pose.name;
    }
    EXPECT_LT(lowest, 0.005f) << pose.name << " floats above the floor";
    // Head and feet are apart: a stretcher can line up with the axis.
    EXPECT_GT((body.head - body.feet).norm(), 0.5f) << pose.name;
  }
}

TEST(Sim, StraightBodyIsAsLongAsItsStature) {
  const PosedBody body = poseBody({1.8f, 1.0f}, standardPoses()[0]);
  const Footprint fp = rasterizeFootprint(body.capsules, 0.01f);
  EXPECT_NEAR(fp.cols * fp.cell, 1.8f, 0.1f);
}

TEST(Sim, GroundTruthMatchesRenderedPoints) {
  const Sample s = generateScene("paper16", 5, 3);
  ASSERT_EQ(s.truth.people.size(), 1u);
  const PersonTruth& gt = s.truth.people[0];
  // Body points are above the floor and inside the truth's footprint (length x width about
  // the centroid).
  const check::BodyPoints body = check::bodyPoints(s, 0, 0.15f, 0.1f);
  ASSERT_GT(body.count, 1000);
  EXPECT_GT(body.lowest, -0.03f);
  EXPECT_LT(body.highest, 0.45f);
  EXPECT_LT(body.outside, body.count / 100);
  for (std::size_t i = 0; i < s.cloud.points.size(); i += 97)  // the rest is floor
    if (s.cloud.hit_person[i] < 0 && isFinite(s.cloud.points[i]))
      EXPECT_LT(std::abs(s.truth.floor.signedDistance(s.cloud.points[i])), 0.05f);
  EXPECT_LT(std::abs(s.truth.floor.signedDistance(gt.head)), 1e-4f);
  EXPECT_NEAR(s.truth.floor.offset, 1.0f, 1e-4f);  // the paper16 camera is 1 m up
  EXPECT_GT(gt.visible, 0.5f);
}

TEST(Sim, DepthNoiseFollowsTheModel) {
  // A wall 2 m in front of a level camera: depth spread ~ sigma(2) = a + b (2 - 0.4)^2.
  Scene scene;
  scene.boxes.push_back({Eigen::Vector3f(2.05f, 0, 1.0f), Eigen::Vector3f(0.1f, 8, 4), 0});
  CameraModel cam;
  cam.dropout = 0.0f;
  Mount mount;
  mount.pitch_deg = 0.0f;
  mount.height = 1.0f;
  const Rendering r = renderCamera(scene, cam, mount, 5);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (const auto& p : r.points)
    if (isFinite(p)) sum += p.z(), sum2 += double(p.z()) * p.z(), ++n;
  ASSERT_GT(n, 200000);
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  const double sigma = cam.noise_a + cam.noise_b * 1.6 * 1.6;
  EXPECT_NEAR(mean, 2.0, 0.01);
  // Quantisation (a 2.3 cm disparity step at 2 m) adds step^2/12 to the variance.
  const double step = 2.0 * 2.0 * cam.disparity_step / (cam.fx * cam.baseline);
  EXPECT_NEAR(sd, std::sqrt(sigma * sigma + step * step / 12.0), 0.25 * sigma + 0.002);
}

TEST(Sim, SameSeedSameScene) {
  const Sample a = generateScene("random", 7, 1), b = generateScene("random", 7, 1);
  ASSERT_EQ(a.cloud.points.size(), b.cloud.points.size());
  for (std::size_t i = 0; i < a.cloud.points.size(); i += 1000)
    EXPECT_TRUE(a.cloud.points[i] == b.cloud.points[i] || (!isFinite(a.cloud.points[i]) && !isFinite(b.cloud.points[i])));
  EXPECT_EQ(a.truth.people.size(), b.truth.people.size());
}

TEST(Sim, LidarPointsAreInTheLidarFrame) {
  const Sample s = generateScene("lidar", 2, 1);
  EXPECT_EQ(s.cloud.width, 0);
  ASSERT_GT(s.cloud.points.size(), 10000u);
  // The floor normal points up (+z) and the sensor is above it.
  EXPECT_GT(s.truth.floor.normal.z(), 0.95f);
  EXPECT_NEAR(s.truth.floor.offset, s.truth.height, 1e-3f);
}

TEST(Sim, UnknownProtocolThrows) {
  EXPECT_THROW((void)generateScene("nonsense", 0, 1), InvalidArgument);
  EXPECT_THROW((void)generateScene("paper16", 16, 1), InvalidArgument);
}
