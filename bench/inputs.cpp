// The benchmarks' inputs (see inputs.hpp).
#include "inputs.hpp"

#include <algorithm>
#include <filesystem>
#include <optional>

#include "cloud_io.hpp"
#include "config_yaml.hpp"
#include "gppc/ground_plane.hpp"
#include "gppc/projection.hpp"
#include "gppc/sim/generate.hpp"

namespace gppc::bench {

namespace {

Input fromSample(const sim::Sample& s, std::array<float, 3> up) {
  Input in;
  in.points = s.cloud.points;
  in.width = s.cloud.width;
  in.height = s.cloud.height;
  in.up = up;
  return in;
}

std::string realPath(const std::string& name) {
  return std::string(GPPC_SHARED_DATA) + "/pcl-testdata/" + name + ".pcd";
}

/// LiDAR scans of one scene (a person 4 m away, a box) with 16, 64 or 128 beams; with the ring
/// field a Velodyne or Ouster driver sends, the scan sorter takes each return's beam from it
/// instead of binning elevations.
Input lidarScan(int beams, bool rings) {
  const sim::LidarModel model = beams == 16   ? sim::LidarModel::vlp16()
                                : beams == 64 ? sim::LidarModel::os1_64()
                                              : sim::LidarModel::uniform(128, -22.5f, 22.5f, 0.35f);
  sim::Mount mount;
  mount.height = 0.8f, mount.pitch_deg = 0.0f;
  sim::Scene scene;
  scene.people.push_back({});
  scene.people.back().position = {4.0f, 1.0f};
  scene.boxes.push_back({Eigen::Vector3f(3.0f, -2.0f, 0.3f), Eigen::Vector3f(0.6f, 0.6f, 0.6f), 0.3f});
  const sim::Rendering scan = sim::renderLidar(scene, model, mount, 1);
  Input in;
  in.points = scan.points;
  in.up = {0, 0, 1};
  if (rings) in.rings = scan.rings;
  return in;
}

/// The paper16 VGA frame, rendered once: the scaled copies and the wide floors are made from it.
const Input& paper16() {
  static const Input frame = fromSample(sim::generateScene("paper16", 5, 31337), {0, -1, 0});
  return frame;
}

/// Growth with the number of points: the VGA scene sampled k times as densely (each copy of a
/// point moved by up to 1 mm), so the scene and its grid stay the same.
Input scaled(const Input& base, int k) {
  Input in;
  in.up = base.up;
  for (int c = 0; c < k; ++c)
    for (std::size_t i = 0; i < base.points.size(); ++i)
      in.points.push_back(base.points[i] + Point3f(0.001f * ((i + c) % 3) / 2.0f, 0.001f * c / k, 0));
  return in;
}

/// Growth with the grid: the same scene on a bare floor that reaches `side` m across (floor
/// points every 5 cm, on the scene's own floor plane), with max_range to match.
Input onFloor(const Input& base, int side) {
  const Plane floor = estimateGroundPlane(base.view(), GroundConfig{}).plane;
  const GroundFrame frame = GroundFrame::fromPlane(floor);
  Input in;
  in.up = base.up;
  in.max_range = static_cast<float>(side);
  for (const auto& p : base.points)
    if (isFinite(p)) in.points.push_back(p);
  const float half = 0.5f * static_cast<float>(side);
  for (float u = -half; u <= half; u += 0.05f)
    for (float v = -half; v <= half; v += 0.05f)
      in.points.push_back(frame.origin + u * frame.axis_u + v * frame.axis_v);
  return in;
}

}  // namespace

std::vector<std::string> inputNames() {
  std::vector<std::string> names = {"sim_vga_paper16", "sim_vga_random"};
  for (const char* name : {"five_people", "office1"})
    if (std::filesystem::exists(realPath(name))) names.push_back(std::string("real_vga_") + name);
  for (const char* name : {"lidar_16", "lidar_64", "lidar_128", "lidar_128_rings", "scale_x1", "scale_x2",
                           "scale_x4", "scale_x8", "grid_4m", "grid_8m", "grid_16m"})
    names.emplace_back(name);
  std::sort(names.begin(), names.end());
  return names;
}

std::optional<Input> makeInput(const std::string& name) {
  const auto names = inputNames();
  if (std::find(names.begin(), names.end(), name) == names.end()) return std::nullopt;
  if (name == "sim_vga_paper16") return paper16();
  if (name == "sim_vga_random") return fromSample(sim::generateScene("random", 3, 31337), {0, -1, 0});
  if (name.rfind("real_vga_", 0) == 0) {
    const auto c = io::loadCloud(realPath(name.substr(9)), std::nullopt);
    return Input{c.points, c.width, c.height, {0, -1, 0}, 0.0f, {}};
  }
  if (name.rfind("lidar_", 0) == 0) return lidarScan(std::stoi(name.substr(6)), name == "lidar_128_rings");
  if (name.rfind("scale_x", 0) == 0) return scaled(paper16(), std::stoi(name.substr(7)));
  return onFloor(paper16(), std::stoi(name.substr(5)));  // grid_<side>m
}

const std::map<std::string, Input>& inputs() {
  static const std::map<std::string, Input> all = [] {
    std::map<std::string, Input> m;
    for (const std::string& name : inputNames()) m[name] = *makeInput(name);
    return m;
  }();
  return all;
}

DetectorConfig lidarPreset() {
  DetectorConfig c = io::loadConfigYaml(GPPC_SOURCE_DIR "/config/lidar.yaml");
  c.match.template_bank = GPPC_SOURCE_DIR "/data/" + c.match.template_bank;
  return c;
}

DetectorConfig configFor(const Input& in) {
  DetectorConfig c;
  c.ground.up = in.up;
  if (in.up[2] == 1) c = lidarPreset();
  if (in.max_range > 0.0f) c.grid.max_range = in.max_range;
  return c;
}

}  // namespace gppc::bench
