// The ROS node's conversions: PointCloud2 in (layouts, types, bad messages), poses and
// markers out, checked end to end on a rendered scene with known ground truth.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <limits>

#include "ros_conversions.hpp"
#include "ros_test_scene.hpp"

using namespace gppc;
using sensor_msgs::PointField;
using Point3f = Eigen::Vector3f;

namespace {

PointField field(const std::string& name, std::uint32_t offset, std::uint8_t type) {
  PointField f;
  f.name = name, f.offset = offset, f.datatype = type, f.count = 1;
  return f;
}

/// A cloud of `points` (row-major, `width` per row) with float or double x y z, an intensity
/// field in between, a uint16 ring and two bytes of padding at the end of every row.
sensor_msgs::PointCloud2 makeMessage(const std::vector<Point3f>& points, std::uint32_t width,
                                     bool doubles, const std::vector<std::uint16_t>& rings) {
  sensor_msgs::PointCloud2 msg;
  const std::uint32_t s = doubles ? 8 : 4;
  const std::uint8_t t = doubles ? PointField::FLOAT64 : PointField::FLOAT32;
  msg.fields = {field("x", 0, t), field("y", s, t), field("intensity", 2 * s, PointField::FLOAT32),
                field("z", 2 * s + 4, t)};
  if (!rings.empty()) msg.fields.push_back(field("ring", 3 * s + 4, PointField::UINT16));
  msg.point_step = 3 * s + 4 + 2;
  msg.width = width;
  msg.height = static_cast<std::uint32_t>(points.size() / width);
  msg.row_step = msg.point_step * width + 2;
  msg.is_bigendian = false;
  msg.data.assign(static_cast<std::size_t>(msg.row_step) * msg.height, 0xAB);
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::uint8_t* p = msg.data.data() + (i / width) * msg.row_step + (i % width) * msg.point_step;
    const std::uint32_t at[3] = {0, s, 2 * s + 4};
    for (int k = 0; k < 3; ++k) {
      if (doubles) {
        const double v = points[i](k);
        std::memcpy(p + at[k], &v, 8);
      } else {
        std::memcpy(p + at[k], &points[i](k), 4);
      }
    }
    if (!rings.empty()) std::memcpy(p + 3 * s + 4, &rings[i], 2);
  }
  return msg;
}

bool same(const Point3f& a, const Point3f& b) {
  return (a.array().isNaN() == b.array().isNaN()).all() && (a.array().isNaN() || a.array() == b.array()).all();
}

std::string errorOf(const sensor_msgs::PointCloud2& msg) {
  try {
    (void)rosio::fromPointCloud2(msg);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(FromPointCloud2, ReadsOrganizedFloatCloudsWithRings) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Point3f> points;
  std::vector<std::uint16_t> rings;
  for (int i = 0; i < 12; ++i) {
    points.emplace_back(0.5f * i, -0.25f * i, i == 5 ? nan : 1.0f + i);
    rings.push_back(static_cast<std::uint16_t>(i % 4));
  }
  const bridge::Points cloud = rosio::fromPointCloud2(makeMessage(points, 4, false, rings));
  ASSERT_EQ(cloud.points.size(), 12u);
  EXPECT_EQ(cloud.width, 4);
  EXPECT_EQ(cloud.height, 3);
  for (int i = 0; i < 12; ++i) EXPECT_TRUE(same(cloud.points[i], points[i])) << i;
  EXPECT_EQ(cloud.rings, rings);
}

TEST(FromPointCloud2, ReadsUnorganizedDoubleClouds) {
  const std::vector<Point3f> points = {{1, 2, 3}, {-4, 5.5f, 0.125f}, {7, 8, 9}};
  const bridge::Points cloud = rosio::fromPointCloud2(makeMessage(points, 3, true, {}));
  EXPECT_EQ(cloud.width, 0);
  EXPECT_EQ(cloud.height, 0);
  EXPECT_TRUE(cloud.rings.empty());
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(same(cloud.points[i], points[i])) << i;
}

TEST(FromPointCloud2, BadMessagesThrowOneLineReasons) {
  const std::vector<Point3f> points(6, Point3f(1, 2, 3));
  auto msg = makeMessage(points, 3, false, {});
  EXPECT_EQ(errorOf(msg), "no error");
  auto no_z = msg;
  no_z.fields.pop_back();
  EXPECT_EQ(errorOf(no_z), "PointCloud2: no field 'z'");
  auto ints = msg;
  ints.fields[0].datatype = PointField::INT32;
  EXPECT_EQ(errorOf(ints), "PointCloud2: field 'x' is not FLOAT32 or FLOAT64");
  auto big = msg;
  big.is_bigendian = true;
  EXPECT_EQ(errorOf(big), "PointCloud2: byte order differs from this machine's");
  auto truncated = msg;
  truncated.data.resize(truncated.data.size() - 20);
  EXPECT_NE(errorOf(truncated).find("bytes of data for 3 x 2 points"), std::string::npos);
  auto outside = msg;
  outside.fields[3].offset = outside.point_step - 2;
  EXPECT_NE(errorOf(outside).find("field 'z' lies beyond point_step"), std::string::npos);
  auto float_ring = msg;
  float_ring.fields.push_back(field("ring", 0, PointField::FLOAT32));
  EXPECT_EQ(errorOf(float_ring), "PointCloud2: field 'ring' is not an integer");
  sensor_msgs::PointCloud2 empty = msg;
  empty.width = empty.height = 0;
  empty.data.clear();
  EXPECT_TRUE(rosio::fromPointCloud2(empty).points.empty());
}

TEST(ToPoseArray, PosesMatchTheGroundTruthOfARenderedScene) {
  // paper16 scene 6: camera pitched 30 deg, the body turned 95 deg; through the message and
  // back, the detector's pose must match the truth.
  const rostest::RosTestScene scene = rostest::paper16Scene(6);
  const auto vec = [](const bridge::Vec3& v) { return Eigen::Vector3f(v[0], v[1], v[2]); };
  const bridge::Points cloud = rosio::fromPointCloud2(makeMessage(scene.cloud.points, 640, false, {}));
  ASSERT_EQ(cloud.height, 480);
  const bridge::Result result = bridge::Detector("").detect(cloud, "test");
  std_msgs::Header header;
  header.frame_id = "camera_depth_optical_frame";
  header.seq = 42;
  const geometry_msgs::PoseArray poses = rosio::toPoseArray(result, header);
  EXPECT_EQ(poses.header.frame_id, "camera_depth_optical_frame");
  EXPECT_EQ(poses.header.seq, 42u);
  ASSERT_EQ(poses.poses.size(), 1u);
  const auto& p = poses.poses[0];
  const Eigen::Vector3f at(p.position.x, p.position.y, p.position.z);
  EXPECT_LT((at - vec(scene.center)).norm(), 0.10f);
  const Eigen::Quaternionf q(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
  EXPECT_NEAR(q.norm(), 1.0f, 1e-4f);
  const Eigen::Matrix3f R = q.toRotationMatrix();
  const Eigen::Vector3f axis = (vec(scene.head) - vec(scene.feet)).normalized();
  EXPECT_GT(R.col(0).dot(axis), std::cos(10.0f * static_cast<float>(M_PI) / 180.0f));  // x to the head
  EXPECT_GT(R.col(2).dot(vec(scene.floor_normal)), 0.999f);                             // z up
  EXPECT_NEAR(R.col(1).dot(R.col(2).cross(R.col(0))), 1.0f, 1e-4f);                   // right-handed

  const visualization_msgs::MarkerArray markers = rosio::toMarkers(result, header);
  ASSERT_EQ(markers.markers.size(), 5u);  // a DELETEALL, then box, arrow, head, score
  EXPECT_EQ(markers.markers[0].action, visualization_msgs::Marker::DELETEALL);
  EXPECT_NEAR(markers.markers[1].scale.x, result.casualties[0].length, 1e-6);
  const auto& head = markers.markers[3].pose.position;
  const Eigen::Vector3f head_at(head.x, head.y, head.z);
  // The sphere floats 0.25 m above the detected head point, which is near the true head.
  EXPECT_LT((head_at - 0.25f * vec(scene.floor_normal) - vec(scene.head)).norm(), 0.2f);
  EXPECT_NE(result.json.find("\"input\":\"test\""), std::string::npos);  // the CLI's JSON line
}

TEST(ToPoseArray, NoFloorNoPosesAndMarkersCleared) {
  bridge::Result none;  // ground not found
  std_msgs::Header header;
  EXPECT_TRUE(rosio::toPoseArray(none, header).poses.empty());
  const auto markers = rosio::toMarkers(none, header);
  ASSERT_EQ(markers.markers.size(), 1u);
  EXPECT_EQ(markers.markers[0].action, visualization_msgs::Marker::DELETEALL);
}
