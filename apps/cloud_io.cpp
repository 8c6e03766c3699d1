#include "cloud_io.hpp"

#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

namespace gppc::io {

namespace {

namespace fs = std::filesystem;

std::runtime_error fail(const std::string& what) { return std::runtime_error(what); }

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool hasXyz(const std::vector<pcl::PCLPointField>& fields) {
  int found = 0;
  for (const auto& f : fields) found += f.name == "x" || f.name == "y" || f.name == "z";
  return found == 3;
}

LoadedCloud fromPcl(const pcl::PointCloud<pcl::PointXYZ>& cloud) {
  LoadedCloud out;
  out.points.reserve(cloud.size());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (const auto& p : cloud.points) {
    Point3f q(p.x, p.y, p.z);
    if (!isFinite(q) || (q.x() == 0.0f && q.y() == 0.0f && q.z() == 0.0f)) q.setConstant(nan);
    else ++out.finite;
    out.points.push_back(q);
  }
  if (cloud.height > 1 && cloud.width * cloud.height == cloud.size()) {
    out.width = static_cast<int>(cloud.width);
    out.height = static_cast<int>(cloud.height);
  }
  return out;
}

/// The integer `ring` field of a blob (Velodyne and Ouster drivers write one), or nothing.
/// Throws for a ring field that is not a single non-negative integer below 65536.
std::vector<std::uint16_t> ringsOf(const pcl::PCLPointCloud2& blob) {
  const auto field = std::find_if(blob.fields.begin(), blob.fields.end(),
                                  [](const pcl::PCLPointField& f) { return lower(f.name) == "ring"; });
  if (field == blob.fields.end()) return {};
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  std::vector<std::uint16_t> rings(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* at = blob.data.data() + i * blob.point_step + field->offset;
    double value = 0;
    switch (field->datatype) {
      case pcl::PCLPointField::UINT8: value = *at; break;
      case pcl::PCLPointField::INT8: value = static_cast<std::int8_t>(*at); break;
      case pcl::PCLPointField::UINT16: { std::uint16_t v; std::memcpy(&v, at, 2); value = v; break; }
      case pcl::PCLPointField::INT16: { std::int16_t v; std::memcpy(&v, at, 2); value = v; break; }
      case pcl::PCLPointField::UINT32: { std::uint32_t v; std::memcpy(&v, at, 4); value = v; break; }
      case pcl::PCLPointField::INT32: { std::int32_t v; std::memcpy(&v, at, 4); value = v; break; }
      default: throw fail("the ring field must be an integer");
    }
    if (value < 0 || value > 65535) throw fail(fmt::format("ring {} of point {} is out of range", value, i));
    rings[i] = static_cast<std::uint16_t>(value);
  }
  return rings;
}

LoadedCloud loadPcd(const std::string& path) {
  pcl::PCDReader reader;
  pcl::PCLPointCloud2 header;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, type = 0;
  unsigned int offset = 0;
  if (reader.readHeader(path, header, origin, orientation, version, type, offset) != 0)
    throw fail("malformed PCD header");
  if (!hasXyz(header.fields)) throw fail("PCD has no x y z fields");
  const std::size_t declared = static_cast<std::size_t>(header.width) * header.height;
  // PCL's binary reader trusts the header; check that the data is there before reading it.
  if (type == 1) {
    const auto bytes = fs::file_size(path);
    std::size_t point_step = 0;
    for (const auto& f : header.fields)
      point_step += static_cast<std::size_t>(std::max<std::uint32_t>(1, f.count)) *
                    pcl::getFieldSize(f.datatype);
    if (bytes < offset + declared * point_step)
      throw fail(fmt::format("truncated binary PCD: header declares {} points ({} bytes), file has {} data bytes",
                             declared, declared * point_step, bytes - std::min<std::uintmax_t>(bytes, offset)));
  }
  pcl::PCLPointCloud2 blob;
  if (reader.read(path, blob) != 0) throw fail("corrupted or truncated PCD data");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl::fromPCLPointCloud2(blob, cloud);
  if (cloud.size() != declared || blob.data.size() < declared * blob.point_step)
    throw fail(fmt::format("PCD data has {} points, header declares {}", cloud.size(), declared));
  LoadedCloud out = fromPcl(cloud);
  out.rings = ringsOf(blob);
  return out;
}

LoadedCloud loadPly(const std::string& path) {
  pcl::PLYReader reader;
  pcl::PCLPointCloud2 blob;
  if (reader.read(path, blob) != 0) throw fail("malformed or truncated PLY");
  if (!hasXyz(blob.fields)) throw fail("PLY has no x y z vertex properties");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl::fromPCLPointCloud2(blob, cloud);
  LoadedCloud out = fromPcl(cloud);
  out.rings = ringsOf(blob);
  return out;
}

LoadedCloud loadDepthPng(const std::string& path, const std::optional<Intrinsics>& k) {
  if (!k) throw fail("a depth PNG needs --intrinsics fx,fy,cx,cy[,depth_scale]");
  const cv::Mat depth = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (depth.empty()) throw fail("not a readable PNG image");
  if (depth.channels() != 1 || depth.depth() != CV_16U)
    throw fail(fmt::format("depth PNG must be 16-bit single-channel, got {}-bit with {} channel(s)",
                           depth.depth() == CV_8U ? 8 : 16, depth.channels()));
  LoadedCloud out;
  out.width = depth.cols;
  out.height = depth.rows;
  out.points.assign(static_cast<std::size_t>(depth.cols) * depth.rows,
                    Point3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const std::uint16_t raw = depth.at<std::uint16_t>(v, u);
      if (raw == 0) continue;  // no return
      const float z = raw * k->depth_scale;
      out.points[static_cast<std::size_t>(v) * depth.cols + u] =
          Point3f((u - k->cx) / k->fx * z, (v - k->cy) / k->fy * z, z);
      ++out.finite;
    }
  return out;
}

}  // namespace

Intrinsics parseIntrinsics(const std::string& text) {
  std::vector<float> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    float x = 0;
    try {
      x = std::stof(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(x))
      throw fail(fmt::format("--intrinsics: '{}' is not a number", item));
    v.push_back(x);
  }
  if (v.size() != 4 && v.size() != 5)
    throw fail("--intrinsics takes fx,fy,cx,cy[,depth_scale]");
  Intrinsics k{v[0], v[1], v[2], v[3], v.size() == 5 ? v[4] : 0.001f};
  if (!(k.fx > 0) || !(k.fy > 0) || !(k.depth_scale > 0))
    throw fail("--intrinsics: fx, fy and depth_scale must be positive");
  return k;
}

LoadedCloud loadCloud(const std::string& path, const std::optional<Intrinsics>& intrinsics) {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // errors come back as text here
  std::error_code ec;
  if (!fs::exists(path, ec)) throw fail("no such file");
  if (fs::is_directory(path, ec)) throw fail("is a directory, not a cloud file");
  if (fs::file_size(path, ec) == 0) throw fail("empty file");
  if (!std::ifstream(path)) throw fail("cannot open for reading");
  const std::string ext = lower(fs::path(path).extension().string());
  LoadedCloud cloud;
  if (ext == ".pcd") cloud = loadPcd(path);
  else if (ext == ".ply") cloud = loadPly(path);
  else if (ext == ".png") cloud = loadDepthPng(path, intrinsics);
  else throw fail(fmt::format("unknown file type '{}' (expected .pcd, .ply or .png)", ext));
  if (cloud.points.empty()) throw fail("the cloud has no points");
  return cloud;
}

void savePcd(const std::string& path, const std::vector<Point3f>& points, int width, int height,
             const std::vector<std::uint16_t>& rings) {
  if (!rings.empty() && rings.size() != points.size())
    throw fail(fmt::format("{}: {} ring numbers for {} points", path, rings.size(), points.size()));
  const bool organized = width > 0 && height > 1 && static_cast<std::size_t>(width) * height == points.size();
  const auto cols = organized ? static_cast<std::uint32_t>(width) : static_cast<std::uint32_t>(points.size());
  const std::uint32_t rows = organized ? static_cast<std::uint32_t>(height) : 1;
  int status = 0;
  if (rings.empty()) {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    cloud.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
      cloud[i] = pcl::PointXYZ(points[i].x(), points[i].y(), points[i].z());
    cloud.width = cols, cloud.height = rows, cloud.is_dense = false;
    status = pcl::io::savePCDFileBinaryCompressed(path, cloud);
  } else {
    // x y z and the ring field packed point by point (14 bytes), as a blob: PCL has no stock
    // point type with a ring.
    pcl::PCLPointCloud2 blob;
    blob.width = cols, blob.height = rows, blob.is_dense = false;
    const auto field = [](const char* name, std::uint32_t offset, std::uint8_t type) {
      pcl::PCLPointField f;
      f.name = name, f.offset = offset, f.datatype = type, f.count = 1;
      return f;
    };
    blob.fields = {field("x", 0, pcl::PCLPointField::FLOAT32), field("y", 4, pcl::PCLPointField::FLOAT32),
                   field("z", 8, pcl::PCLPointField::FLOAT32), field("ring", 12, pcl::PCLPointField::UINT16)};
    blob.point_step = 14;
    blob.row_step = blob.point_step * blob.width;
    blob.data.resize(static_cast<std::size_t>(blob.point_step) * points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      std::uint8_t* at = blob.data.data() + i * blob.point_step;
      std::memcpy(at, points[i].data(), 3 * sizeof(float));
      std::memcpy(at + 12, &rings[i], sizeof(std::uint16_t));
    }
    status = pcl::PCDWriter().writeBinaryCompressed(path, blob);
  }
  if (status != 0) throw fail(fmt::format("{}: cannot write PCD", path));
}

}  // namespace gppc::io
