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

DetectionResult run(const std::string& path) {
  const auto cloud = io::loadCloud(path, std::nullopt);
  return Detector().detect(cloud.view());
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

TEST(RealScenes, RealLyingPeopleOnASyntheticFloorAreFound) {
  // The MANIFEST: level Kinect v2, floor normal -y, floor ~1 cm below the lowest body point.
  // Add a floor with the sensor's noise, hidden behind the body as the camera would see it.
  const std::string dir = kData + "/real-fallen-dev";
  REQUIRE_DATA(dir);
  for (const char* name : {"fallen_person_0000.pcd", "fallen_person_0024.pcd",
                           "fallen_person_0042.pcd", "fallen_person_0045.pcd"}) {
    auto cloud = io::loadCloud(dir + "/" + name, std::nullopt);
    float floor_y = -1e9f;
    Eigen::Vector3f mean = Eigen::Vector3f::Zero();
    int n = 0;
    for (const auto& p : cloud.points)
      if (isFinite(p)) floor_y = std::max(floor_y, p.y()), mean += p, ++n;
    mean /= n;
    floor_y += 0.01f;
    // Floor points on the Kinect v2 pixel grid where the body does not block the ray. The
    // body blocks it inside its silhouette, even where dark clothing returned no depth (the
    // legs of 0000): the silhouette is taken as the row and column spans of the body pixels.
    const float fx = 363.24f, cx = 257.5f, cy = 203.21f;
    std::vector<int> row_lo(424, 512), row_hi(424, -1), col_lo(512, 424), col_hi(512, -1);
    for (const auto& p : cloud.points)
      if (isFinite(p)) {
        const int u = static_cast<int>(fx * p.x() / p.z() + cx), v = static_cast<int>(fx * p.y() / p.z() + cy);
        if (u < 0 || u >= 512 || v < 0 || v >= 424) continue;
        row_lo[v] = std::min(row_lo[v], u - 2), row_hi[v] = std::max(row_hi[v], u + 2);
        col_lo[u] = std::min(col_lo[u], v - 2), col_hi[u] = std::max(col_hi[u], v + 2);
      }
    std::vector<char> body_px(512 * 424, 0);
    for (int v = 0; v < 424; ++v)
      for (int u = 0; u < 512; ++u)
        body_px[v * 512 + u] = (u >= row_lo[v] && u <= row_hi[v]) || (v >= col_lo[u] && v <= col_hi[u]);
    std::mt19937 rng(7);
    std::normal_distribution<float> noise(0.0f, 0.005f);
    std::vector<Point3f> scene(cloud.points.begin(), cloud.points.end());
    for (int v = 212; v < 424; ++v)
      for (int u = 0; u < 512; u += 1) {
        if (body_px[v * 512 + u]) continue;
        const float dy = (v - cy) / fx;
        if (dy <= 0.05f) continue;
        const float z = floor_y / dy;
        if (z > 6.0f) continue;
        scene.emplace_back((u - cx) / fx * z, floor_y + noise(rng), z);
      }
    if (const char* dump = std::getenv("GPPC_DUMP_DIR"))  // for a look with `gppc detect --png`
      io::savePcd(std::string(dump) + "/" + name, scene, 0, 0);
    // At the default config. These clouds were used to design the bank and the relief factor
    // (they score 0.42-0.50 against a threshold of 0.4), so this is a check, not a measurement.
    const DetectionResult r = Detector().detect({scene});
    ASSERT_TRUE(r.ground.found) << name;
    ASSERT_GE(r.casualties.size(), 1u) << name;
    const Casualty& c = r.casualties.front();
    Eigen::Vector3f centre = mean;
    centre.y() = floor_y;
    EXPECT_LT((c.center - centre).norm(), 0.4f) << name;
  }
}
