#include "config_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <variant>

#include <fmt/format.h>

namespace gppc::io {

namespace {

using FieldRef = std::variant<bool*, float*, int*, std::uint64_t*, std::string*, std::array<float, 3>*>;

struct Field {
  const char* section;
  const char* key;
  FieldRef ref;
  const char* unit;
};

/// Every config field once: the YAML reader and writer both walk this list.
std::vector<Field> fields(DetectorConfig& c) {
  auto& g = c.ground;
  auto& p = c.projection;
  auto& m = c.match;
  return {
      {"ground", "distance_threshold", &g.distance_threshold, "m"},
      {"ground", "noise_growth", &g.noise_growth, "1/m"},
      {"ground", "probability", &g.probability, "0..1"},
      {"ground", "max_iterations", &g.max_iterations, "count"},
      {"ground", "up", &g.up, "sensor-frame vector"},
      {"ground", "max_tilt_deg", &g.max_tilt_deg, "deg"},
      {"ground", "min_ground_fraction", &g.min_ground_fraction, "0..1"},
      {"ground", "min_ground_points", &g.min_ground_points, "count"},
      {"ground", "sample_size", &g.sample_size, "count"},
      {"ground", "refit_size", &g.refit_size, "count"},
      {"ground", "normal_voxel_size", &g.normal_voxel_size, "m"},
      {"ground", "max_planes", &g.max_planes, "count"},
      {"ground", "seed", &g.seed, "integer"},
      {"projection", "min_height", &p.min_height, "m"},
      {"projection", "max_height", &p.max_height, "m"},
      {"grid", "cell_size", &c.grid.cell_size, "m"},
      {"grid", "max_range", &c.grid.max_range, "m"},
      {"scan", "fill_surface", &c.scan.fill_surface, "true/false"},
      {"scan", "max_ring_gap", &c.scan.max_ring_gap, "m"},
      {"scan", "max_column_gap", &c.scan.max_column_gap, "m"},
      {"scan", "max_step", &c.scan.max_step, "m"},
      {"match", "angle_step_deg", &m.angle_step_deg, "deg"},
      {"match", "score_threshold", &m.score_threshold, "0..1"},
      {"match", "nms_distance", &m.nms_distance, "m"},
      {"match", "min_blob_area", &m.min_blob_area, "m^2"},
      {"match", "max_blob_extent", &m.max_blob_extent, "m"},
      {"match", "join_radius", &m.join_radius, "m"},
      {"match", "occluded_credit", &m.occluded_credit, "0..1"},
      {"match", "refine_angle_steps", &m.refine_angle_steps, "count"},
      {"match", "coarse_turn_deg", &m.coarse_turn_deg, "deg"},
      {"match", "coarse_turn_first_deg", &m.coarse_turn_first_deg, "deg"},
      {"match", "template_bank", &m.template_bank, "path; empty: built in (the CLI: data/templates.txt)"},
      {"match", "threads", &m.threads, "count"},
      {"compute", "avx2", &c.compute.avx2, "true/false"},
  };
}

namespace fs = std::filesystem;

constexpr float kShippedBankCell = 0.02f;  // cell size of data/templates.txt [m]
constexpr const char* kShippedBank = "templates.txt";  // the default bank's file name

/// A bank shipped with gppc, by file name: installed, else in the source tree's data/; empty
/// when neither has it.
std::string shippedBank(const std::string& name) {
  for (const char* folder : {GPPC_INSTALLED_DATA, GPPC_SOURCE_DATA}) {
    const fs::path path = fs::path(folder) / name;
    if (fs::is_regular_file(path)) return path.string();
  }
  return {};
}

/// A template_bank named in a config file: the path as given when it exists, else next to the
/// config file, else among the banks shipped with gppc (so that config/lidar.yaml can name
/// templates_lidar.txt wherever it is run from). Unchanged when none exists: loading reports it.
std::string resolveBank(const std::string& bank, const std::string& config_path) {
  const fs::path given(bank);
  if (given.is_absolute() || fs::exists(given)) return bank;
  const fs::path beside = fs::path(config_path).parent_path() / given;
  if (fs::is_regular_file(beside)) return beside.string();
  const std::string shipped = shippedBank(bank);
  return shipped.empty() ? bank : shipped;
}

}  // namespace

DetectorConfig loadConfigYaml(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(fmt::format("{}: cannot read config file", path));
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(fmt::format("{}: {}", path, e.what()));
  }
  DetectorConfig config;
  if (root.IsNull()) return config;
  if (!root.IsMap()) throw std::runtime_error(fmt::format("{}: expected a map of sections", path));
  const auto all = fields(config);
  for (const auto& section : root) {
    const auto name = section.first.as<std::string>();
    if (!section.second.IsMap())
      throw std::runtime_error(fmt::format("{}: section '{}' must be a map", path, name));
    for (const auto& entry : section.second) {
      const auto key = entry.first.as<std::string>();
      const auto it = std::find_if(all.begin(), all.end(), [&](const Field& f) {
        return name == f.section && key == f.key;
      });
      if (it == all.end())
        throw std::runtime_error(fmt::format("{}: unknown key '{}.{}'", path, name, key));
      try {
        std::visit(
            [&](auto* target) {
              using T = std::remove_pointer_t<decltype(target)>;
              if constexpr (std::is_same_v<T, std::array<float, 3>>) {
                const auto v = entry.second.as<std::vector<float>>();
                if (v.size() != 3) throw YAML::Exception(YAML::Mark(), "needs 3 numbers");
                std::copy(v.begin(), v.end(), target->begin());
              } else {
                *target = entry.second.as<T>();
              }
            },
            it->ref);
      } catch (const YAML::Exception&) {
        throw std::runtime_error(
            fmt::format("{}: '{}.{}' has a value of the wrong type ({})", path, name, key, it->unit));
      }
    }
  }
  try {
    validate(config);
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("{}: {}", path, e.what()));
  }
  return config;
}

std::string configToYaml(const DetectorConfig& config) {
  DetectorConfig copy = config;
  std::ostringstream out;
  std::string section;
  for (const Field& f : fields(copy)) {
    if (section != f.section) out << (section.empty() ? "" : "\n") << f.section << ":\n";
    section = f.section;
    const std::string value = std::visit(
        [](auto* v) -> std::string {
          using T = std::remove_pointer_t<decltype(v)>;
          if constexpr (std::is_same_v<T, std::array<float, 3>>)
            return fmt::format("[{}, {}, {}]", (*v)[0], (*v)[1], (*v)[2]);
          else if constexpr (std::is_same_v<T, std::string>)
            return fmt::format("\"{}\"", *v);
          else
            return fmt::format("{}", *v);
        },
        f.ref);
    out << fmt::format("  {}: {}  # {}\n", f.key, value, f.unit);
  }
  return out.str();
}

DetectorConfig configFrom(const std::string& path) {
  DetectorConfig config = path.empty() ? DetectorConfig{} : loadConfigYaml(path);
  if (config.match.template_bank.empty() && std::abs(config.grid.cell_size - kShippedBankCell) < 1e-6f)
    config.match.template_bank = shippedBank(kShippedBank);
  else if (!config.match.template_bank.empty())
    config.match.template_bank = resolveBank(config.match.template_bank, path);
  return config;
}

}  // namespace gppc::io
