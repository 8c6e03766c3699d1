// The YAML config file: keys are the DetectorConfig fields, section.key, one to one.
#pragma once

#include <string>

#include "gppc/config.hpp"

namespace gppc::io {

/// Reads a YAML file whose sections and keys are those of DetectorConfig (ground, projection,
/// grid, match); a key left out keeps its default. Unknown keys, wrong types and absurd values
/// throw std::runtime_error with a one-line reason.
[[nodiscard]] DetectorConfig loadConfigYaml(const std::string& path);

/// The config as YAML, with each key's unit as a comment (`gppc config` prints the defaults).
[[nodiscard]] std::string configToYaml(const DetectorConfig& config);

}  // namespace gppc::io
