// File input: every supported format reads back; every bad input gives a clear error.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "cloud_io.hpp"
#include "config_yaml.hpp"

using namespace gppc;
namespace fs = std::filesystem;

namespace {

std::string tmp(const std::string& name) { return (fs::path(::testing::TempDir()) / name).string(); }

void write(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

std::string errorOf(const std::string& path, std::optional<io::Intrinsics> k = std::nullopt) {
  try {
    (void)io::loadCloud(path, k);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

const char* kAsciiPcd =
    "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
    "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n1 2 3 9\nnan nan nan 0\n0.5 0.25 2 1\n";

}  // namespace

TEST(LoadCloud, AsciiPcdWithExtraFields) {
  write(tmp("a.pcd"), kAsciiPcd);
  const auto c = io::loadCloud(tmp("a.pcd"), std::nullopt);
  ASSERT_EQ(c.points.size(), 3u);
  EXPECT_EQ(c.finite, 2);
  EXPECT_EQ(c.points[0], Point3f(1, 2, 3));
  EXPECT_FALSE(isFinite(c.points[1]));
}

TEST(LoadCloud, ALidarDriversRingField) {
  write(tmp("r.pcd"),
        "VERSION 0.7\nFIELDS x y z intensity ring\nSIZE 4 4 4 4 2\nTYPE F F F F U\nCOUNT 1 1 1 1 1\n"
        "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n1 2 3 9 15\n4 5 6 0 0\n7 8 9 1 7\n");
  const auto c = io::loadCloud(tmp("r.pcd"), std::nullopt);
  EXPECT_EQ(c.rings, (std::vector<std::uint16_t>{15, 0, 7}));
  EXPECT_EQ(c.view().rings.size(), 3u);
  EXPECT_EQ(c.points[2], Point3f(7, 8, 9));
  EXPECT_TRUE(io::loadCloud(tmp("a.pcd"), std::nullopt).rings.empty());  // no ring field
  write(tmp("rf.pcd"),
        "VERSION 0.7\nFIELDS x y z ring\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
        "WIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3 0.5\n");
  EXPECT_NE(errorOf(tmp("rf.pcd")).find("ring field must be an integer"), std::string::npos)
      << errorOf(tmp("rf.pcd"));
}

TEST(LoadCloud, ARingFieldWrittenWithTheScanReadsBack) {
  // What `gppc sim` writes for a LiDAR scan: x y z and each return's beam.
  std::vector<Point3f> pts;
  std::vector<std::uint16_t> rings;
  for (int i = 0; i < 50; ++i) pts.emplace_back(0.1f * i, -0.3f * i, 0.01f * i - 0.8f), rings.push_back(static_cast<std::uint16_t>((i * 7) % 128));
  rings[3] = 65535;
  io::savePcd(tmp("ring.pcd"), pts, 0, 0, rings);
  const auto c = io::loadCloud(tmp("ring.pcd"), std::nullopt);
  EXPECT_EQ(c.points, pts);
  EXPECT_EQ(c.rings, rings);
  EXPECT_EQ(c.width, 0);
  rings.pop_back();  // one short
  EXPECT_THROW(io::savePcd(tmp("ring2.pcd"), pts, 0, 0, rings), std::runtime_error);
}

TEST(LoadCloud, BinaryCompressedOrganizedRoundTrip) {
  std::vector<Point3f> pts;
  for (int i = 0; i < 12; ++i) pts.emplace_back(0.1f * i, 0.2f, 1.0f + i);
  pts[5].setConstant(std::numeric_limits<float>::quiet_NaN());
  io::savePcd(tmp("b.pcd"), pts, 4, 3);
  const auto c = io::loadCloud(tmp("b.pcd"), std::nullopt);
  EXPECT_EQ(c.width, 4);
  EXPECT_EQ(c.height, 3);
  EXPECT_EQ(c.finite, 11);
  EXPECT_EQ(c.points[7], pts[7]);
  EXPECT_TRUE(c.view().organized());
}

TEST(LoadCloud, AsciiAndBinaryPly) {
  write(tmp("a.ply"), "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                      "property float z\nend_header\n1 2 3\n4 5 6\n");
  auto c = io::loadCloud(tmp("a.ply"), std::nullopt);
  ASSERT_EQ(c.points.size(), 2u);
  EXPECT_EQ(c.points[1], Point3f(4, 5, 6));
  std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
                    "property float y\nproperty float z\nend_header\n";
  const float v[6] = {1, 2, 3, 7, 8, 9};
  bin.append(reinterpret_cast<const char*>(v), sizeof v);
  write(tmp("b.ply"), bin);
  c = io::loadCloud(tmp("b.ply"), std::nullopt);
  ASSERT_EQ(c.points.size(), 2u);
  EXPECT_EQ(c.points[1], Point3f(7, 8, 9));
}

TEST(LoadCloud, DepthPngWithIntrinsics) {
  cv::Mat depth(4, 6, CV_16UC1, cv::Scalar(2000));
  depth.at<std::uint16_t>(1, 2) = 0;  // no return
  cv::imwrite(tmp("d.png"), depth);
  const auto c = io::loadCloud(tmp("d.png"), io::parseIntrinsics("500,500,3,2"));
  EXPECT_EQ(c.width, 6);
  EXPECT_EQ(c.height, 4);
  EXPECT_EQ(c.finite, 23);
  EXPECT_NEAR(c.points[0].z(), 2.0f, 1e-6f);
  EXPECT_NEAR(c.points[0].x(), (0 - 3) / 500.0f * 2.0f, 1e-6f);
}

TEST(LoadCloud, BadInputsGiveClearErrors) {
  EXPECT_NE(errorOf(tmp("missing.pcd")).find("no such file"), std::string::npos);
  EXPECT_NE(errorOf(::testing::TempDir()).find("directory"), std::string::npos);
  write(tmp("empty.pcd"), "");
  EXPECT_NE(errorOf(tmp("empty.pcd")).find("empty"), std::string::npos);
  // Truncated binary data: the header promises 1000 points.
  std::string trunc = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1000\n"
                      "HEIGHT 1\nPOINTS 1000\nDATA binary\n";
  trunc.append(120, '\0');
  write(tmp("trunc.pcd"), trunc);
  EXPECT_NE(errorOf(tmp("trunc.pcd")).find("truncated"), std::string::npos);
  // Header and data disagree: 5 points declared, 3 given.
  std::string mismatch = kAsciiPcd;
  mismatch.replace(mismatch.find("WIDTH 3"), 7, "WIDTH 5");
  mismatch.replace(mismatch.find("POINTS 3"), 8, "POINTS 5");
  write(tmp("mismatch.pcd"), mismatch);
  EXPECT_FALSE(errorOf(tmp("mismatch.pcd")).empty());
  write(tmp("garbage.pcd"), "this is not a point cloud\n");
  EXPECT_FALSE(errorOf(tmp("garbage.pcd")).empty());
  write(tmp("noxyz.pcd"), "VERSION 0.7\nFIELDS a b\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2\n");
  EXPECT_NE(errorOf(tmp("noxyz.pcd")).find("x y z"), std::string::npos);
  write(tmp("x.xyz"), "1 2 3\n");
  EXPECT_NE(errorOf(tmp("x.xyz")).find("unknown file type"), std::string::npos);
}

TEST(LoadCloud, DepthPngErrors) {
  cv::imwrite(tmp("d16.png"), cv::Mat(4, 4, CV_16UC1, cv::Scalar(1000)));
  EXPECT_NE(errorOf(tmp("d16.png")).find("intrinsics"), std::string::npos);
  cv::imwrite(tmp("d8.png"), cv::Mat(4, 4, CV_8UC1, cv::Scalar(100)));
  EXPECT_NE(errorOf(tmp("d8.png"), io::Intrinsics{500, 500, 2, 2}).find("16-bit"), std::string::npos);
  EXPECT_THROW((void)io::parseIntrinsics("500,abc,1,1"), std::runtime_error);
  EXPECT_THROW((void)io::parseIntrinsics("500,500"), std::runtime_error);
  EXPECT_THROW((void)io::parseIntrinsics("-5,500,1,1"), std::runtime_error);
}

TEST(ConfigYaml, KeysMapOntoTheStruct) {
  write(tmp("c.yaml"), "ground:\n  up: [0, 0, 1]\n  noise_growth: 0\nmatch:\n  score_threshold: 0.7\n"
                       "scan:\n  fill_surface: true\n");
  const DetectorConfig c = io::loadConfigYaml(tmp("c.yaml"));
  EXPECT_TRUE(c.scan.fill_surface);
  EXPECT_EQ(c.ground.up[2], 1.0f);
  EXPECT_EQ(c.ground.noise_growth, 0.0f);
  EXPECT_FLOAT_EQ(c.match.score_threshold, 0.7f);
  EXPECT_EQ(c.grid.cell_size, DetectorConfig{}.grid.cell_size);  // untouched keys keep defaults
  // The dump of the defaults reads back as the defaults.
  write(tmp("d.yaml"), io::configToYaml(DetectorConfig{}));
  EXPECT_EQ(io::loadConfigYaml(tmp("d.yaml")).match.angle_step_deg, DetectorConfig{}.match.angle_step_deg);
}

TEST(ConfigYaml, RejectsUnknownKeysWrongTypesAndAbsurdValues) {
  write(tmp("u.yaml"), "ground:\n  distance_treshold: 0.02\n");
  EXPECT_THROW((void)io::loadConfigYaml(tmp("u.yaml")), std::runtime_error);
  write(tmp("t.yaml"), "grid:\n  cell_size: small\n");
  EXPECT_THROW((void)io::loadConfigYaml(tmp("t.yaml")), std::runtime_error);
  write(tmp("v.yaml"), "grid:\n  cell_size: -0.02\n");
  EXPECT_THROW((void)io::loadConfigYaml(tmp("v.yaml")), std::runtime_error);
  write(tmp("b.yaml"), "scan:\n  fill_surface: maybe\n");
  EXPECT_THROW((void)io::loadConfigYaml(tmp("b.yaml")), std::runtime_error);
  write(tmp("o.yaml"), "match:\n  occluded_credit: 1.5\n");
  EXPECT_THROW((void)io::loadConfigYaml(tmp("o.yaml")), std::runtime_error);
}

TEST(ConfigYaml, ShippedPresetsLoad) {
  for (const char* name : {"xtion.yaml", "lidar.yaml"}) {
    const DetectorConfig c = io::loadConfigYaml(std::string(GPPC_SOURCE_DIR) + "/config/" + name);
    EXPECT_NO_THROW(validate(c)) << name;
  }
}
