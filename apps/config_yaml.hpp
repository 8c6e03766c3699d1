// The YAML config file: keys are the DetectorConfig fields, section.key, one to one.
#pragma once

#include <string>

#include "gppc/config.hpp"

namespace gppc::io {

/// Reads a YAML file whose sections and keys are those of DetectorConfig (ground, projection,
/// grid, match); a key left out keeps its default. Unknown keys, wrong types and absurd values
/// throw std::runtime_error with a one-line reason.
[[nodiscard]] DetectorConfig loadConfigYaml(const std::string& path);

/// The config the CLI and the ROS node run with: the YAML file's (the defaults when `path` is
/// empty), its template_bank resolved as given, else next to the config file, else among the
/// banks shipped with gppc (installed, or the source tree's data/). Without a template_bank
/// key the shipped default bank is loaded when it matches the grid's cell size; otherwise the
/// library builds the same bank in memory. Throws as loadConfigYaml.
[[nodiscard]] DetectorConfig configFrom(const std::string& path);

/// The config as YAML, with each key's unit as a comment (`gppc config` prints the defaults).
[[nodiscard]] std::string configToYaml(const DetectorConfig& config);

}  // namespace gppc::io
