// JSON of `gppc detect` lines, simulator ground truth and evaluation reports.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "gppc/detector.hpp"
#include "gppc/eval/evaluate.hpp"
#include "gppc/sim/generate.hpp"

namespace gppc::io {

/// One line of `gppc detect` output (the CLI contract).
[[nodiscard]] nlohmann::json detectionJson(const std::string& input, const DetectionResult& r);
[[nodiscard]] nlohmann::json truthJson(const sim::SceneTruth& truth);
/// Throws std::runtime_error naming the missing or malformed field.
[[nodiscard]] sim::SceneTruth truthFromJson(const nlohmann::json& j);
[[nodiscard]] std::vector<eval::DetectionRecord> detectionsFromJson(const nlohmann::json& line);
[[nodiscard]] nlohmann::json reportJson(const eval::Report& report);

}  // namespace gppc::io
