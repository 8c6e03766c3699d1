#include "gppc/config.hpp"

#include <cmath>

#include <fmt/format.h>

#include "gppc/types.hpp"

namespace gppc {

namespace {

void require(bool ok, const char* key, double value, const char* what) {
  if (!ok) throw InvalidArgument(fmt::format("{} must be {}, got {}", key, what, value));
}

bool finite(double v) { return std::isfinite(v); }

}  // namespace

void validate(const DetectorConfig& c) {
  const auto& g = c.ground;
  require(finite(g.distance_threshold) && g.distance_threshold > 0 && g.distance_threshold < 1,
          "ground.distance_threshold", g.distance_threshold, "in (0, 1) m");
  require(finite(g.noise_growth) && g.noise_growth >= 0 && g.noise_growth < 1,
          "ground.noise_growth", g.noise_growth, "in [0, 1) 1/m");
  require(g.probability > 0 && g.probability < 1, "ground.probability", g.probability,
          "in (0, 1)");
  require(g.max_iterations >= 1 && g.max_iterations <= 10000000, "ground.max_iterations",
          g.max_iterations, "in [1, 1e7]");
  const double up_norm = std::sqrt(double(g.up[0]) * g.up[0] + double(g.up[1]) * g.up[1] +
                                   double(g.up[2]) * g.up[2]);
  require(finite(up_norm) && up_norm > 1e-6, "|ground.up|", up_norm, "a non-zero vector");
  require(g.max_tilt_deg > 0 && g.max_tilt_deg < 90, "ground.max_tilt_deg", g.max_tilt_deg,
          "in (0, 90) deg");
  require(g.min_ground_fraction >= 0 && g.min_ground_fraction < 1, "ground.min_ground_fraction",
          g.min_ground_fraction, "in [0, 1)");
  require(g.min_ground_points >= 3, "ground.min_ground_points", g.min_ground_points, ">= 3");
  require(g.sample_size >= 16, "ground.sample_size", g.sample_size, ">= 16");
  require(g.refit_size >= 16, "ground.refit_size", g.refit_size, ">= 16");
  require(finite(g.normal_voxel_size) && g.normal_voxel_size > 0.01 && g.normal_voxel_size < 5,
          "ground.normal_voxel_size", g.normal_voxel_size, "in (0.01, 5) m");
  require(g.max_planes >= 1 && g.max_planes <= 20, "ground.max_planes", g.max_planes,
          "in [1, 20]");
  const auto& p = c.projection;
  require(finite(p.min_height) && p.min_height >= 0, "projection.min_height", p.min_height,
          ">= 0 m");
  require(finite(p.max_height) && p.max_height > p.min_height && p.max_height < 10,
          "projection.max_height", p.max_height, "above min_height and below 10 m");
  require(finite(c.grid.cell_size) && c.grid.cell_size >= 0.005 && c.grid.cell_size <= 0.2,
          "grid.cell_size", c.grid.cell_size, "in [0.005, 0.2] m");
  require(finite(c.grid.max_range) && c.grid.max_range > 0.5 && c.grid.max_range <= 100,
          "grid.max_range", c.grid.max_range, "in (0.5, 100] m");
  const auto& s = c.scan;
  require(finite(s.max_ring_gap) && s.max_ring_gap > 0 && s.max_ring_gap <= 5, "scan.max_ring_gap",
          s.max_ring_gap, "in (0, 5] m");
  require(finite(s.max_column_gap) && s.max_column_gap > 0 && s.max_column_gap <= 5,
          "scan.max_column_gap", s.max_column_gap, "in (0, 5] m");
  require(finite(s.max_step) && s.max_step >= 0 && s.max_step <= 1, "scan.max_step", s.max_step,
          "in [0, 1] m");
  const auto& m = c.match;
  require(m.angle_step_deg > 0 && m.angle_step_deg <= 90, "match.angle_step_deg",
          m.angle_step_deg, "in (0, 90] deg");
  require(m.score_threshold >= 0 && m.score_threshold <= 1, "match.score_threshold",
          m.score_threshold, "in [0, 1]");
  require(finite(m.nms_distance) && m.nms_distance >= 0, "match.nms_distance", m.nms_distance,
          ">= 0 m");
  require(finite(m.min_blob_area) && m.min_blob_area >= 0, "match.min_blob_area",
          m.min_blob_area, ">= 0 m^2");
  require(finite(m.max_blob_extent) && m.max_blob_extent > 0, "match.max_blob_extent",
          m.max_blob_extent, "> 0 m");
  require(finite(m.join_radius) && m.join_radius >= 0 && m.join_radius < 1, "match.join_radius",
          m.join_radius, "in [0, 1) m");
  require(finite(m.occluded_credit) && m.occluded_credit >= 0 && m.occluded_credit <= 1,
          "match.occluded_credit", m.occluded_credit, "in [0, 1]");
  require(m.refine_angle_steps >= 0 && m.refine_angle_steps <= 8, "match.refine_angle_steps",
          m.refine_angle_steps, "in [0, 8]");
  require(finite(m.coarse_turn_deg) && m.coarse_turn_deg >= 0 && m.coarse_turn_deg <= 90,
          "match.coarse_turn_deg", m.coarse_turn_deg, "in [0, 90] deg");
  require(finite(m.coarse_turn_first_deg) && m.coarse_turn_first_deg >= 0 &&
              m.coarse_turn_first_deg <= m.coarse_turn_deg,
          "match.coarse_turn_first_deg", m.coarse_turn_first_deg, "in [0, match.coarse_turn_deg] deg");
  require(m.threads >= 1 && m.threads <= 64, "match.threads", m.threads, "in [1, 64]");
}

}  // namespace gppc
