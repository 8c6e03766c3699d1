// Real sensor scenes of ../shared/data: floors found, standing people and clutter are not
// casualties, and a real lying person placed on a floor is found.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "cloud_io.hpp"
#include "gppc/detector.hpp"

using namespace gppc;
namespace fs = std::filesystem;

namespace {

const std::string kData = GPPC_SHARED_DATA;

#define REQUIRE_DATA(path)                                                           \
  if (!fs::exists(path)) GTEST_SKIP() << "skipped: " << path << " is absent (../shared/data)"

float angleDeg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  return std::acos(std::min(1.0f, std::abs(a.normalized().dot(b.normalized())))) * 180.0f / float(M_PI);
}

/// The detector at the default config, built once (building rotates the whole bank).
const Detector& defaultDetector() {
  static const Detector detector;
  return detector;
}

DetectionResult run(const std::string& path) {
  const auto cloud = io::loadCloud(path, std::nullopt);
  return defaultDetector().detect(cloud.view());
}

}  // namespace

TEST(RealScenes, FivePeopleStandingFloorMatchesPclAndNoCasualty) {
  const std::string path = kData + "/pcl-testdata/five_people.pcd";
  REQUIRE_DATA(path);
  const DetectionResult r = run(path);
  ASSERT_TRUE(r.ground.found);
  EXPECT_LT(angleDeg(r.ground.plane.normal, {-0.0103586f, 0.997011f, 0.0765573f}), 2.0f);
  EXPECT_NEAR(r.ground.plane.offset, 1.26614f, 0.06f);
  EXPECT_TRUE(r.casualties.empty());
}

TEST(RealScenes, OfficeAndCarpetHaveAFloorAndNoCasualty) {
  for (const char* name : {"office1.pcd", "milk_cartoon_all_small_clorox.pcd"}) {
    const std::string path = kData + "/pcl-testdata/" + name;
    REQUIRE_DATA(path);
    const DetectionResult r = run(path);
    ASSERT_TRUE(r.ground.found) << name;
    // The floor faces the camera's up (-y) within the tilt bound, and the camera is above it.
    EXPECT_LT(angleDeg(r.ground.plane.normal, {0, -1, 0}), 65.0f) << name;
    EXPECT_GT(r.ground.plane.offset, 0.2f) << name;
    EXPECT_TRUE(r.casualties.empty()) << name;
  }
}

namespace {

const char* const kFallen[] = {"fallen_person_0000.pcd", "fallen_person_0024.pcd",
                               "fallen_person_0042.pcd", "fallen_person_0045.pcd"};

/// A real lying person with a floor under it, as the Kinect v2 would have seen it. The MANIFEST:
/// level camera, floor normal -y, floor ~1 cm below the lowest body point. `floor` holds floor
/// points at y = 0 (x right, z forward); they are moved to the body's floor, and those that
/// the body hides are dropped. The body hides the floor inside its silhouette, even where dark
/// clothing returned no depth (the legs of 0000): the silhouette is taken as the row and
/// column spans of the body's pixels.
struct Composite {
  std::vector<Point3f> scene;
  Eigen::Vector3f centre;  // the body's centroid, on the floor
};

Composite composite(const std::vector<Point3f>& body, const std::vector<Point3f>& floor) {
  float floor_y = -1e9f;
  Eigen::Vector3f mean = Eigen::Vector3f::Zero();
  int n = 0;
  for (const auto& p : body)
    if (isFinite(p)) floor_y = std::max(floor_y, p.y()), mean += p, ++n;
  mean /= static_cast<float>(n);
  floor_y += 0.01f;
  const float fx = 363.24f, cx = 257.5f, cy = 203.21f;  // ir_camera_info.yaml
  std::vector<int> row_lo(424, 512), row_hi(424, -1), col_lo(512, 424), col_hi(512, -1);
  for (const auto& p : body)
    if (isFinite(p)) {
      const int u = static_cast<int>(fx * p.x() / p.z() + cx), v = static_cast<int>(fx * p.y() / p.z() + cy);
      if (u < 0 || u >= 512 || v < 0 || v >= 424) continue;
      row_lo[v] = std::min(row_lo[v], u - 2), row_hi[v] = std::max(row_hi[v], u + 2);
      col_lo[u] = std::min(col_lo[u], v - 2), col_hi[u] = std::max(col_hi[u], v + 2);
    }
  const auto hidden = [&](const Point3f& p) {
    const int u = static_cast<int>(fx * p.x() / p.z() + cx), v = static_cast<int>(fx * p.y() / p.z() + cy);
    if (u < 0 || u >= 512 || v < 0 || v >= 424) return true;  // out of the Kinect's view
    return (u >= row_lo[v] && u <= row_hi[v]) || (v >= col_lo[u] && v <= col_hi[u]);
  };
  Composite c;
  c.scene.assign(body.begin(), body.end());
  for (Point3f p : floor) {
    p.y() += floor_y;
    if (p.z() > 0.3f && !hidden(p)) c.scene.push_back(p);
  }
  c.centre = mean;
  c.centre.y() = floor_y;
  return c;
}

void expectFound(const Composite& c, const std::string& name) {
  if (const char* dump = std::getenv("GPPC_DUMP_DIR"))  // for a look with `gppc detect --png`
    io::savePcd(std::string(dump) + "/" + name, c.scene, 0, 0);
  // At the default config. These clouds were used to design the bank and the relief factor
  // (on the synthetic floor they score 0.42-0.50 against a threshold of 0.4), so this is a
  // check, not a measurement.
  const DetectionResult r = defaultDetector().detect({c.scene});
  ASSERT_TRUE(r.ground.found) << name;
  ASSERT_GE(r.casualties.size(), 1u) << name;
  EXPECT_LT((r.casualties.front().center - c.centre).norm(), 0.4f) << name;
}

}  // namespace

TEST(RealScenes, RealLyingPeopleOnASyntheticFloorAreFound) {
  const std::string dir = kData + "/real-fallen-dev";
  REQUIRE_DATA(dir);
  // Floor points on the Kinect v2 pixel grid, with the sensor's noise.
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 0.005f);
  std::vector<Point3f> floor;
  const float fx = 363.24f, cx = 257.5f, cy = 203.21f, height = 1.21f;
  for (int v = 212; v < 424; ++v)
    for (int u = 0; u < 512; ++u) {
      const float dy = (v - cy) / fx;
      if (dy <= 0.05f) continue;
      const float z = height / dy;
      if (z > 6.0f) continue;
      floor.emplace_back((u - cx) / fx * z, noise(rng), z);
    }
  for (const char* name : kFallen) {
    const auto cloud = io::loadCloud(dir + "/" + name, std::nullopt);
    expectFound(composite(cloud.points, floor), name);
  }
}

TEST(RealScenes, RealLyingPeopleOnARealFloorAreFound) {
  // The floor of five_people.pcd (a Kinect v1 looking down at an office floor), levelled and
  // moved under each body.
  const std::string dir = kData + "/real-fallen-dev";
  const std::string room = kData + "/pcl-testdata/five_people.pcd";
  REQUIRE_DATA(dir);
  REQUIRE_DATA(room);
  const auto scene = io::loadCloud(room, std::nullopt);
  const DetectionResult r = defaultDetector().detect(scene.view());
  ASSERT_TRUE(r.ground.found);
  const Plane& plane = r.ground.plane;
  // Rotate the floor's normal (toward the camera) onto -y, then put the floor at y = 0.
  const Eigen::Matrix3f R =
      Eigen::Quaternionf::FromTwoVectors(plane.normal, Eigen::Vector3f(0, -1, 0)).toRotationMatrix();
  std::vector<Point3f> floor;
  for (const auto& p : scene.points)
    if (isFinite(p) && std::abs(plane.signedDistance(p)) < 0.02f) {
      Point3f q = R * p;
      q.y() -= plane.offset;  // the camera is |offset| above the floor
      floor.push_back(q);
    }
  ASSERT_GT(floor.size(), 20000u);
  for (const char* name : kFallen) {
    const auto cloud = io::loadCloud(dir + "/" + name, std::nullopt);
    expectFound(composite(cloud.points, floor), std::string("realfloor_") + name);
  }
}
