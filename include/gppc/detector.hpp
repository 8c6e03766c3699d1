// The whole method in one call: Alg. 1 of the paper.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "gppc/body_matcher.hpp"
#include "gppc/config.hpp"
#include "gppc/grid_map.hpp"
#include "gppc/ground_plane.hpp"
#include "gppc/projection.hpp"

namespace gppc {

/// A person lying on the floor, in the input cloud's frame [m]. All points lie on the floor.
struct Casualty {
  float score = 0.0f;  ///< [0, 1]
  Point3f center = Point3f::Zero();  ///< centroid of the body's footprint
  Point3f head = Point3f::Zero();    ///< head end of the body's long axis
  Point3f feet = Point3f::Zero();    ///< feet end of it
  float length = 0.0f;  ///< footprint extent along feet->head [m]
  float width = 0.0f;   ///< footprint extent across it [m]
  std::string pose;     ///< name of the best-matching template
};

/// Wall-clock time of each stage [ms].
/// Wall time of each stage of one frame [ms].
struct StageTimes {
  double ground = 0;
  double project = 0;  ///< projection and grid map, one stage in the detector
  double grid = 0;     ///< the scan's surface fill (scan.fill_surface; 0 without)
  double match = 0;
  double total = 0;
};

struct DetectionResult {
  GroundResult ground;     ///< the plane, or why there is none
  int ground_inliers = 0;  ///< points of the whole cloud within the ground band
  std::vector<Casualty> casualties;  ///< strongest first
  GroundFrame frame;                 ///< the grid's frame on the plane
  GridMap grid;                      ///< with the scan's surface when scan.fill_surface; for pictures and diagnostics
  std::vector<BodyMatch> matches;    ///< the casualties in grid-plane coordinates
  /// Rings of the scan image whose surface was filled; -1 when scan.fill_surface is off, 0
  /// when the cloud has no ring structure (then nothing was filled: not a LiDAR scan, or not
  /// in the LiDAR's frame with z its spin axis).
  int scan_rings = -1;
  StageTimes timing_ms;
};

/// Holds the rotated template bank, so that frames after the first cost only detection.
class Detector {
 public:
  /// Validates the config and loads the bank (config.match.template_bank, or the built-in
  /// one). Throws InvalidArgument or std::runtime_error with a one-line reason.
  explicit Detector(DetectorConfig config = {});

  /// 1. ground plane by RANSAC; 2. remove its points and project the rest onto it;
  /// 3. grid map; 4. bodies by rotated template matching; 5. back to the sensor frame.
  [[nodiscard]] DetectionResult detect(const CloudView& cloud) const;

  [[nodiscard]] const DetectorConfig& config() const { return config_; }
  [[nodiscard]] const BodyMatcher& matcher() const { return matcher_; }

 private:
  DetectorConfig config_;
  BodyMatcher matcher_;
};

/// One-off convenience: builds a Detector and runs it once.
[[nodiscard]] DetectionResult detect(const CloudView& cloud, const DetectorConfig& config = {});

}  // namespace gppc
