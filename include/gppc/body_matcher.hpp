// Stage 4: bodies in the grid map by rotated template matching (paper, Sec. IV-D).
#pragma once

#include <memory>
#include <vector>

#include "gppc/config.hpp"
#include "gppc/grid_map.hpp"
#include "gppc/template_bank.hpp"

namespace gppc {

/// A body found in the grid map, in plane coordinates (GroundFrame u, v) [m].
struct BodyMatch {
  float score = 0.0f;           ///< [0, 1]
  int template_index = -1;      ///< into the bank
  float heading = 0.0f;         ///< angle of the feet->head axis from +u toward +v [rad]
  Eigen::Vector2f center = Eigen::Vector2f::Zero();  ///< footprint centroid
  Eigen::Vector2f head = Eigen::Vector2f::Zero();
  Eigen::Vector2f feet = Eigen::Vector2f::Zero();
  float length = 0.0f;
  float width = 0.0f;
};

/// Matches a template bank against grid maps. Each template is rotated once, at
/// construction, in steps of config.angle_step_deg over the full circle (the head end matters).
///
/// Beyond the paper's binary TM_CCOEFF matching, the score of a placement weighs the evidence of
/// three cell states. A template body cell seen occupied earns up to 1 (more when its height
/// agrees with the body's expected height profile), one seen free costs 1 (0.2 within 4 cm of
/// an occupied cell: a limb a little off the template), one unknown (hidden, out of view, dark
/// clothing that returns no depth) is no evidence either way; occupied cells in a ring around
/// the body cost too (a body does not continue into furniture). The evidence is normalised by
/// the known part of the template (with a square-root coverage factor), and multiplied by a
/// shape factor, 0.1 + 0.1 * (correlation of observed and expected heights) + 0.8 * relief: the
/// relief is how much the tops of 10 cm slices across the body's axis vary once a linear trend
/// is removed (a body rises at the head, chest and hips; a box, a bench or a rolled carpet is
/// the same all along). See placementScore() in body_matcher.cpp.
///
/// Candidate regions are the connected groups of occupied cells (gaps under join_radius
/// bridged); placements are searched around each on a half-resolution grid, the best refined
/// at full resolution, and overlapping detections suppressed (weaker centre within
/// nms_distance).
class BodyMatcher {
 public:
  /// compute chooses the kernels (ComputeConfig): the results do not depend on it.
  BodyMatcher(TemplateBank bank, const MatchConfig& config, const ComputeConfig& compute = {});
  ~BodyMatcher();
  BodyMatcher(BodyMatcher&&) noexcept;
  BodyMatcher& operator=(BodyMatcher&&) noexcept;

  /// The casualties on a grid, strongest first. Safe to call from several threads at once.
  /// Each calling thread keeps buffers from one call to the next, so that frames reuse their
  /// pages: about 25 bytes per cell of the part of the grid that the search reaches (the whole
  /// grid at worst: 35 MB for a LiDAR's 24 m x 24 m grid).
  /// Throws InvalidArgument for a grid whose layers do not hold cols x rows cells, whose cell
  /// size is not the bank's, or with a height that is not finite where the search reads it
  /// (around the regions of occupied cells).
  [[nodiscard]] std::vector<BodyMatch> match(const GridMap& grid) const;
  /// The grid's resolution a score is taken at: the full one, or the search's half-resolution
  /// level (cells twice the size, a placement at cell (col / 2, row / 2) rounded).
  enum class Level { kFull, kHalf };
  /// Score of one placement: template t turned by `rotation` [rad] (its body-frame +x onto the
  /// grid's +u rotated toward +v) with its centroid at cell (col, row), as the search takes it at
  /// that level (at half resolution with the prefix sums its bounds and ring count read). For
  /// tests and diagnostics.
  [[nodiscard]] float scoreAt(const GridMap& grid, int t, float rotation, float col,
                              float row, Level level = Level::kFull) const;
  /// The same score worked out cell by cell in floating point. The search sums the evidence in
  /// whole units, its heights rounded to the millimetre (at most 1/240 of a cell's credit per
  /// cell; under 3e-4 of a score in the test that compares them): this is that exact computation.
  [[nodiscard]] float referenceScoreAt(const GridMap& grid, int t, float rotation, float col,
                                       float row, Level level = Level::kFull) const;
  [[nodiscard]] const TemplateBank& bank() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gppc
