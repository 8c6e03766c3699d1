// The whole pipeline on rendered scenes with known truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "gppc/detector.hpp"
#include "gppc/sim/generate.hpp"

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
}

TEST(Detector, EmptyCloudIsNoGroundNotACrash) {
  const DetectionResult r = detect({});
  EXPECT_FALSE(r.ground.found);
  EXPECT_TRUE(r.casualties.empty());
}
