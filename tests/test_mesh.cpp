// The simulator's triangle meshes: OBJ loading, the ray caster against brute force, the
// MakeHuman body laid on the floor and rendered with ground truth that matches its points.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "gppc/sim/generate.hpp"
#include "sim_checks.hpp"

using namespace gppc;
using namespace gppc::sim;
namespace fs = std::filesystem;

namespace {

std::string writeFile(const std::string& name, const std::string& text) {
  const fs::path path = fs::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

const std::string kMakeHuman = std::string(GPPC_SHARED_DATA) + "/makehuman-basemesh/base.obj";

}  // namespace

TEST(LoadObjGroup, TakesOneGroupSplitsPolygonsAndScales) {
  const std::string path = writeFile("gppc_test_group.obj",
                                     "# two groups\n"
                                     "v 0 0 0\nv 10 0 0\nv 10 10 0\nv 0 10 0\nv 5 5 5\n"
                                     "g other\nf 1 2 5\n"
                                     "g body\nf 1/1 2/2 3/3 4/4\nf -1//1 1//1 2//1\n");
  const TriangleMesh mesh = loadObjGroup(path, "body", 0.1f);
  ASSERT_EQ(mesh.triangles.size(), 3u);  // the quad as two, and the triangle with -1 = vertex 5
  ASSERT_EQ(mesh.vertices.size(), 5u);
  EXPECT_FLOAT_EQ(mesh.vertices[2].x(), 1.0f);
  EXPECT_FLOAT_EQ(mesh.vertices[4].z(), 0.5f);
  EXPECT_EQ(mesh.triangles[2](0), 4);
  EXPECT_EQ(loadObjGroup(path, "other", 1.0f).vertices.size(), 3u);  // only the used vertices
}

TEST(LoadObjGroup, MalformedFilesThrowWithTheLine) {
  const auto message = [](const std::string& text, const std::string& group) {
    try {
      (void)loadObjGroup(writeFile("gppc_test_bad.obj", text), group, 1.0f);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("v 0 0 0\nv 1 x 0\n", "").find("bad.obj:2: a vertex"), std::string::npos);
  EXPECT_NE(message("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "").find(":4: face refers to vertex 9"),
            std::string::npos);
  EXPECT_NE(message("v 0 0 0\nf 1 a 1\n", "").find(":2: bad face corner 'a'"), std::string::npos);
  EXPECT_NE(message("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "body").find("no faces in group 'body'"),
            std::string::npos);
  EXPECT_THROW((void)loadObjGroup("/nonexistent/gppc.obj", "", 1.0f), std::runtime_error);
}

TEST(MeshRaycaster, AgreesWithBruteForce) {
  // A random soup of 2000 small triangles in a 1 m cube, rays from outside toward it.
  std::mt19937 gen(11);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f), small(-0.05f, 0.05f);
  TriangleMesh mesh;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3f c(u(gen), u(gen), u(gen));
    for (int k = 0; k < 3; ++k) mesh.vertices.push_back(c + Eigen::Vector3f(small(gen), small(gen), small(gen)));
    mesh.triangles.emplace_back(3 * i, 3 * i + 1, 3 * i + 2);
  }
  const MeshRaycaster caster(mesh);
  int hits = 0;
  for (int r = 0; r < 3000; ++r) {
    const Eigen::Vector3f origin = Eigen::Vector3f(u(gen), u(gen), u(gen)).normalized() * 2.0f;
    const Eigen::Vector3f dir = (Eigen::Vector3f(u(gen), u(gen), u(gen)) * 0.8f - origin).normalized();
    const float fast = caster.cast(origin, dir), slow = caster.castBruteForce(origin, dir);
    ASSERT_EQ(std::isfinite(fast), std::isfinite(slow)) << "ray " << r;
    if (!std::isfinite(slow)) continue;
    EXPECT_FLOAT_EQ(fast, slow);
    ++hits;
  }
  EXPECT_GT(hits, 1000);  // the test sees hits and misses
  EXPECT_LT(hits, 2900);
}

TEST(RasterizeMesh, SquareSeenFromAbove) {
  // A 0.5 m square at 0.3 m and a smaller one above it at 0.4 m: the top one wins.
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0.3f}, {0.5f, 0, 0.3f}, {0.5f, 0.5f, 0.3f}, {0, 0.5f, 0.3f},
                   {0.1f, 0.1f, 0.4f}, {0.2f, 0.1f, 0.4f}, {0.2f, 0.2f, 0.4f}, {0.1f, 0.2f, 0.4f}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
  const Footprint fp = rasterizeMesh(mesh, 0.01f);
  EXPECT_NEAR(fp.area(), 2500, 60);  // 50 x 50 cells, give or take the edges
  const auto at = [&](float x, float y) {
    return fp.height[static_cast<std::size_t>((y - fp.lo.y()) / fp.cell) * fp.cols +
                     static_cast<std::size_t>((x - fp.lo.x()) / fp.cell)];
  };
  EXPECT_FLOAT_EQ(at(0.3f, 0.3f), 0.3f);
  EXPECT_FLOAT_EQ(at(0.15f, 0.15f), 0.4f);
  EXPECT_FLOAT_EQ(at(-0.005f, 0.3f), 0.0f);  // the margin cell left of the square
  EXPECT_NEAR(fp.centroid().x(), 0.25f, 0.01f);
}

TEST(MakeHuman, LaidBodyRestsOnTheFloorAtItsStature) {
  if (!fs::exists(kMakeHuman)) GTEST_SKIP() << "skipped: " << kMakeHuman << " is absent (../shared/data)";
  const HumanMesh human = loadMakeHuman(kMakeHuman);
  EXPECT_NEAR(human.ankle[0].x(), -human.ankle[1].x(), 0.01f);  // a symmetric body
  EXPECT_LT(human.ankle[0].y(), human.shoulder[0].y() - 1.0f);
  EXPECT_THROW((void)layMesh(human, {1.8f, 1.0f}, Lying::kSide), InvalidArgument);
  for (const Lying lying : {Lying::kSupine, Lying::kProne}) {
    const LaidMesh laid = layMesh(human, {1.8f, 1.0f}, lying);
    float lo = 1e9f, hi = -1e9f, top = 0.0f;
    for (const auto& v : laid.mesh.vertices) lo = std::min(lo, v.x()), hi = std::max(hi, v.x()), top = std::max(top, v.z());
    const float bottom = std::min_element(laid.mesh.vertices.begin(), laid.mesh.vertices.end(),
                                          [](auto& a, auto& b) { return a.z() < b.z(); })->z();
    EXPECT_NEAR(bottom, 0.0f, 1e-5f);
    // Pointed feet make the lying body a little longer than standing.
    EXPECT_GT(hi - lo, 1.8f);
    EXPECT_LT(hi - lo, 1.95f);
    EXPECT_GT((laid.head - laid.feet).x(), 1.4f);
    EXPECT_NEAR((laid.head - laid.feet).y(), 0.0f, 0.05f);
    // No limb sticks up: a lying adult is under 0.3 m supine or prone.
    EXPECT_LT(top, 0.3f);
    EXPECT_GT(top, 0.15f);
  }
}

TEST(MakeHuman, GroundTruthMatchesRenderedPoints) {
  if (!fs::exists(kMakeHuman)) GTEST_SKIP() << "skipped: " << kMakeHuman << " is absent (../shared/data)";
  Assets assets;
  assets.human_mesh = std::make_shared<const HumanMesh>(loadMakeHuman(kMakeHuman));
  EXPECT_THROW((void)generateScene("makehuman", 0, 1), InvalidArgument);  // no mesh given
  int people = 0;
  for (int index = 0; index < 4; ++index) {
    const Sample s = generateScene("makehuman", index, 3, assets);
    for (int k = 0; k < static_cast<int>(s.truth.people.size()); ++k, ++people) {
      const PersonTruth& gt = s.truth.people[k];
      EXPECT_TRUE(gt.pose == "makehuman_supine" || gt.pose == "makehuman_prone") << gt.pose;
      const check::BodyPoints body = check::bodyPoints(s, k, 0.1f, 0.1f);
      EXPECT_GT(body.lowest, -0.03f);
      EXPECT_LT(body.highest, 0.35f);
      if (gt.visible > 0.3f) EXPECT_GT(body.count, 500);
      EXPECT_LE(body.outside, body.count / 100);
      EXPECT_NEAR(gt.length, gt.stature, 0.2f);
    }
  }
  EXPECT_GE(people, 4);
}

TEST(MakeHuman, LidarScansHitTheMesh) {
  if (!fs::exists(kMakeHuman)) GTEST_SKIP() << "skipped: " << kMakeHuman << " is absent (../shared/data)";
  Assets assets;
  assets.human_mesh = std::make_shared<const HumanMesh>(loadMakeHuman(kMakeHuman));
  int scored = 0;
  for (int index = 0; index < 12; ++index) {
    const Sample s = generateScene("makehuman_lidar", index, 4, assets);
    EXPECT_EQ(s.cloud.width, 0);
    for (int k = 0; k < static_cast<int>(s.truth.people.size()); ++k) {
      const check::BodyPoints body = check::bodyPoints(s, k, 0.1f, 0.1f);
      EXPECT_GT(body.lowest, -0.06f);  // LiDAR range noise: 1.5 cm sigma
      EXPECT_LT(body.highest, 0.38f);
      EXPECT_LE(body.outside, body.count / 50 + 1);
      if (s.truth.people[k].visible < 0.5f) continue;
      EXPECT_GT(body.count, 20);
      ++scored;
    }
  }
  EXPECT_GE(scored, 3);
}
