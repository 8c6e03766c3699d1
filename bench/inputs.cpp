// The benchmarks' inputs (see inputs.hpp).
#include "inputs.hpp"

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

}  // namespace

const std::map<std::string, Input>& inputs() {
  static const std::map<std::string, Input> all = [] {
    std::map<std::string, Input> m;
    m["sim_vga_paper16"] = fromSample(sim::generateScene("paper16", 5, 31337), {0, -1, 0});
    m["sim_vga_random"] = fromSample(sim::generateScene("random", 3, 31337), {0, -1, 0});
    for (const char* name : {"five_people", "office1"}) {
      const std::string path = std::string(GPPC_SHARED_DATA) + "/pcl-testdata/" + name + ".pcd";
      if (!std::filesystem::exists(path)) continue;
      const auto c = io::loadCloud(path, std::nullopt);
      m[std::string("real_vga_") + name] = Input{c.points, c.width, c.height, {0, -1, 0}, 0.0f, {}};
    }
    // LiDAR scans of one scene (a person 4 m away, a box) with 16, 64 and 128 beams.
    for (const auto& [beams, model] :
         {std::pair{16, sim::LidarModel::vlp16()}, {64, sim::LidarModel::os1_64()},
          {128, sim::LidarModel::uniform(128, -22.5f, 22.5f, 0.35f)}}) {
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
      m["lidar_" + std::to_string(beams)] = in;
      // The same scan with the ring field a Velodyne or Ouster driver sends, so that the scan
      // sorter takes each return's beam from it instead of binning elevations.
      if (beams == 128) {
        in.rings = scan.rings;
        m["lidar_128_rings"] = in;
      }
    }
    // Growth with the number of points: the VGA scene sampled 1, 2, 4 and 8 times as densely
    // (each copy of a point moved by up to 1 mm), so the scene and its grid stay the same.
    const Input& base = m["sim_vga_paper16"];
    for (const int k : {1, 2, 4, 8}) {
      Input in;
      in.up = base.up;
      for (int c = 0; c < k; ++c)
        for (std::size_t i = 0; i < base.points.size(); ++i)
          in.points.push_back(base.points[i] + Point3f(0.001f * ((i + c) % 3) / 2.0f, 0.001f * c / k, 0));
      m["scale_x" + std::to_string(k)] = in;
    }
    // Growth with the grid: the same scene on a bare floor that reaches 4, 8 and 16 m across
    // (floor points every 5 cm, on the scene's own floor plane), with max_range to match.
    const Plane floor = estimateGroundPlane(base.view(), GroundConfig{}).plane;
    const GroundFrame frame = GroundFrame::fromPlane(floor);
    for (const int side : {4, 8, 16}) {
      Input in;
      in.up = base.up;
      in.max_range = static_cast<float>(side);
      for (const auto& p : base.points)
        if (isFinite(p)) in.points.push_back(p);
      const float half = 0.5f * static_cast<float>(side);
      for (float u = -half; u <= half; u += 0.05f)
        for (float v = -half; v <= half; v += 0.05f)
          in.points.push_back(frame.origin + u * frame.axis_u + v * frame.axis_v);
      m["grid_" + std::to_string(side) + "m"] = in;
    }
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
