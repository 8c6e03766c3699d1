#include "ros_conversions.hpp"

#include <Eigen/Geometry>
#include <cstring>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace gppc::rosio {

namespace {

using sensor_msgs::PointField;

const PointField* findField(const sensor_msgs::PointCloud2& msg, const std::string& name) {
  for (const auto& f : msg.fields)
    if (f.name == name) return &f;
  return nullptr;
}

std::size_t sizeOf(std::uint8_t datatype) {
  switch (datatype) {
    case PointField::INT8: case PointField::UINT8: return 1;
    case PointField::INT16: case PointField::UINT16: return 2;
    case PointField::INT32: case PointField::UINT32: case PointField::FLOAT32: return 4;
    case PointField::FLOAT64: return 8;
    default: return 0;
  }
}

template <typename T>
T readAs(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

double readNumber(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case PointField::INT8: return readAs<std::int8_t>(p);
    case PointField::UINT8: return readAs<std::uint8_t>(p);
    case PointField::INT16: return readAs<std::int16_t>(p);
    case PointField::UINT16: return readAs<std::uint16_t>(p);
    case PointField::INT32: return readAs<std::int32_t>(p);
    case PointField::UINT32: return readAs<std::uint32_t>(p);
    case PointField::FLOAT32: return readAs<float>(p);
    default: return readAs<double>(p);
  }
}

Eigen::Vector3f vec(const bridge::Vec3& v) { return {v[0], v[1], v[2]}; }

geometry_msgs::Point toMsg(const Eigen::Vector3f& p) {
  geometry_msgs::Point m;
  m.x = p.x(), m.y = p.y(), m.z = p.z();
  return m;
}

/// The casualty's frame: x toward the head, z the floor's normal.
Eigen::Quaternionf bodyOrientation(const bridge::Casualty& c, const Eigen::Vector3f& up) {
  Eigen::Vector3f x = vec(c.head) - vec(c.feet);
  x -= x.dot(up) * up;  // head and feet are on the floor: this only removes rounding
  x = x.norm() > 1e-6f ? x.normalized() : up.unitOrthogonal();
  Eigen::Matrix3f R;
  R.col(0) = x;
  R.col(1) = up.cross(x);
  R.col(2) = up;
  return Eigen::Quaternionf(R).normalized();
}

geometry_msgs::Pose poseOf(const Eigen::Vector3f& at, const Eigen::Quaternionf& q) {
  geometry_msgs::Pose pose;
  pose.position = toMsg(at);
  pose.orientation.x = q.x(), pose.orientation.y = q.y(), pose.orientation.z = q.z(), pose.orientation.w = q.w();
  return pose;
}

}  // namespace

bridge::Points fromPointCloud2(const sensor_msgs::PointCloud2& msg) {
  const std::uint16_t one = 1;
  const bool big_endian_host = *reinterpret_cast<const std::uint8_t*>(&one) == 0;
  if (static_cast<bool>(msg.is_bigendian) != big_endian_host)
    throw std::runtime_error("PointCloud2: byte order differs from this machine's");
  const PointField* axes[3] = {findField(msg, "x"), findField(msg, "y"), findField(msg, "z")};
  for (int k = 0; k < 3; ++k) {
    if (!axes[k]) throw std::runtime_error(fmt::format("PointCloud2: no field '{}'", "xyz"[k]));
    if (axes[k]->datatype != PointField::FLOAT32 && axes[k]->datatype != PointField::FLOAT64)
      throw std::runtime_error(fmt::format("PointCloud2: field '{}' is not FLOAT32 or FLOAT64", "xyz"[k]));
  }
  const PointField* ring = findField(msg, "ring");
  if (ring && (ring->datatype == PointField::FLOAT32 || ring->datatype == PointField::FLOAT64 || sizeOf(ring->datatype) == 0))
    throw std::runtime_error("PointCloud2: field 'ring' is not an integer");
  const std::size_t n = static_cast<std::size_t>(msg.width) * msg.height;
  for (const PointField* f : {axes[0], axes[1], axes[2], ring})
    if (f && f->offset + sizeOf(f->datatype) > msg.point_step)
      throw std::runtime_error(fmt::format("PointCloud2: field '{}' lies beyond point_step {}", f->name, msg.point_step));
  if (msg.height > 0 && (static_cast<std::size_t>(msg.row_step) < static_cast<std::size_t>(msg.point_step) * msg.width ||
                         msg.data.size() < static_cast<std::size_t>(msg.row_step) * (msg.height - 1) +
                                               static_cast<std::size_t>(msg.point_step) * msg.width))
    throw std::runtime_error(fmt::format("PointCloud2: {} bytes of data for {} x {} points of {} bytes (row_step {})",
                                         msg.data.size(), msg.width, msg.height, msg.point_step, msg.row_step));
  bridge::Points cloud;
  cloud.points.reserve(n);
  if (ring) cloud.rings.reserve(n);
  for (std::uint32_t r = 0; r < msg.height; ++r)
    for (std::uint32_t c = 0; c < msg.width; ++c) {
      const std::uint8_t* p = msg.data.data() + static_cast<std::size_t>(r) * msg.row_step +
                              static_cast<std::size_t>(c) * msg.point_step;
      Eigen::Vector3f q;
      for (int k = 0; k < 3; ++k) q(k) = static_cast<float>(readNumber(p + axes[k]->offset, axes[k]->datatype));
      cloud.points.push_back(q);
      if (ring) {
        const double b = readNumber(p + ring->offset, ring->datatype);
        cloud.rings.push_back(b >= 0 && b <= 65535 ? static_cast<std::uint16_t>(b) : std::uint16_t{0});
      }
    }
  if (msg.height > 1) cloud.width = static_cast<int>(msg.width), cloud.height = static_cast<int>(msg.height);
  return cloud;
}

geometry_msgs::PoseArray toPoseArray(const bridge::Result& result, const std_msgs::Header& header) {
  geometry_msgs::PoseArray out;
  out.header = header;
  if (!result.ground_found) return out;
  for (const bridge::Casualty& c : result.casualties)
    out.poses.push_back(poseOf(vec(c.center), bodyOrientation(c, vec(result.ground_normal))));
  return out;
}

visualization_msgs::MarkerArray toMarkers(const bridge::Result& result, const std_msgs::Header& header) {
  using visualization_msgs::Marker;
  visualization_msgs::MarkerArray out;
  Marker clear;
  clear.header = header;
  clear.action = Marker::DELETEALL;
  out.markers.push_back(clear);
  if (!result.ground_found) return out;
  const Eigen::Vector3f up = vec(result.ground_normal);
  int id = 0;
  for (const bridge::Casualty& c : result.casualties) {
    const Eigen::Quaternionf q = bodyOrientation(c, up);
    const Eigen::Vector3f center = vec(c.center), head_at = vec(c.head), feet = vec(c.feet);
    const auto marker = [&](int type, const char* ns) {
      Marker m;
      m.header = header;
      m.ns = ns;
      m.id = id;
      m.type = type;
      m.action = Marker::ADD;
      m.pose.orientation.w = 1.0;
      m.color.a = 0.8f;
      return m;
    };
    Marker box = marker(Marker::CUBE, "gppc/footprint");
    box.pose = poseOf(center + 0.1f * up, q);
    box.scale.x = c.length, box.scale.y = c.width, box.scale.z = 0.2;
    box.color.g = 0.8f, box.color.a = 0.4f;
    Marker arrow = marker(Marker::ARROW, "gppc/axis");
    arrow.points = {toMsg(feet + 0.25f * up), toMsg(head_at + 0.25f * up)};
    arrow.scale.x = 0.04, arrow.scale.y = 0.08, arrow.scale.z = 0.1;
    arrow.color.r = 1.0f, arrow.color.g = 0.6f;
    Marker head = marker(Marker::SPHERE, "gppc/head");
    head.pose.position = toMsg(head_at + 0.25f * up);
    head.scale.x = head.scale.y = head.scale.z = 0.15;
    head.color.r = 1.0f;
    Marker text = marker(Marker::TEXT_VIEW_FACING, "gppc/score");
    text.pose.position = toMsg(center + 0.5f * up);
    text.scale.z = 0.15;
    text.color.r = text.color.g = text.color.b = 1.0f;
    text.text = fmt::format("{:.2f} {}", c.score, c.pose);
    for (Marker* m : {&box, &arrow, &head, &text}) out.markers.push_back(*m);
    ++id;
  }
  return out;
}

}  // namespace gppc::rosio
