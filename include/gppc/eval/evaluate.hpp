// Scoring detections against ground truth: precision, recall, AP, localisation errors.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "gppc/sim/generate.hpp"

namespace gppc::eval {

struct DetectionRecord {
  float score = 0.0f;
  Point3f center = Point3f::Zero(), head = Point3f::Zero(), feet = Point3f::Zero();
};

struct SceneRecord {
  std::string id;  ///< the scene's file stem
  sim::SceneTruth truth;
  std::vector<DetectionRecord> detections;
};

struct EvalConfig {
  float match_distance = 0.4f;  ///< a match needs the centres this close [m]
  /// People with less of their body in view than this are "don't care": finding them is not
  /// a false alarm, missing them is not a miss.
  float min_visible = 0.5f;
};

/// Counts and errors of one group of scenes or people.
struct Metrics {
  int scenes = 0, positives = 0, ignored = 0, tp = 0, fp = 0, fn = 0;
  double precision = 0, recall = 0, f1 = 0, average_precision = 0;
  double center_error_median = 0, center_error_p90 = 0;  ///< [m]
  double axis_error_median = 0;                          ///< modulo 180 deg [deg]
  double head_accuracy = 0;      ///< share of matches with the head end right
  double fp_per_scene = 0;
};

/// A miss or a false alarm, for the contact sheet.
struct Failure {
  std::string id;
  std::string kind;  ///< "miss" or "false_alarm"
  float score = 0.0f;
  std::string what;  ///< pose of the missed person, or "detection"
  Point3f where = Point3f::Zero();
};

struct Report {
  Metrics overall;
  std::map<std::string, Metrics> by_pose, by_sensor, by_pitch, by_visibility, by_range;
  std::vector<Failure> failures;  ///< worst first: misses by visibility, false alarms by score
};

/// Greedy matching by score within each scene: the strongest detection takes the nearest
/// unmatched person within match_distance.
[[nodiscard]] Report evaluate(const std::vector<SceneRecord>& scenes, const EvalConfig& config);

}  // namespace gppc::eval
