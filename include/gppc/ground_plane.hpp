// Stage 1: the ground plane by RANSAC (paper, Sec. IV-A, Alg. 2, Eq. (1)-(2)).
#pragma once

#include <optional>
#include <span>
#include <string>

#include "gppc/config.hpp"
#include "gppc/types.hpp"

namespace gppc {

/// Eq. (2): iterations N needed so that, with probability p, at least one sample of m points
/// is free of outliers when a share u of the points are inliers: N = log(1-p) / log(1-u^m).
/// (The paper prints (1-v)^m in the denominator; Eq. (1) shows u^m is meant.) Clamped to
/// [1, cap]; u <= 0 gives cap.
[[nodiscard]] int ransacIterationCount(double p, double u, int m, int cap);

/// The plane through three points, with its normal oriented so that the origin (the sensor)
/// lies on its positive side; nothing when the points are (nearly) collinear or the plane
/// passes through the origin.
[[nodiscard]] std::optional<Plane> planeThroughPoints(const Point3f& a, const Point3f& b,
                                                      const Point3f& c);

/// Total least squares plane of the points (smallest principal axis of their covariance),
/// oriented toward the origin. Nothing for fewer than 3 points or a degenerate set.
[[nodiscard]] std::optional<Plane> fitPlaneLeastSquares(std::span<const Point3f> points);

struct RansacOptions {
  float threshold = 0.02f;       ///< inlier distance t at zero range [m]
  float threshold_growth = 0.0f;  ///< t(r) = threshold + threshold_growth * |p|^2 [1/m]
  double probability = 0.99;     ///< p of Eq. (2)
  int max_iterations = 2000;     ///< cap on N
  /// When set, only planes whose sensor-facing normal is within max_tilt_deg of `up` count.
  std::optional<Eigen::Vector3f> up;
  float max_tilt_deg = 90.0f;
  std::uint64_t seed = 1;
};

struct RansacResult {
  bool found = false;
  Plane plane;          ///< best hypothesis refined by least squares on its inliers
  int inliers = 0;      ///< inliers of the best hypothesis among the input points
  int iterations = 0;   ///< samples drawn: at least required_iterations, more when the best
                        ///< hypothesis turned up after that many
  int required_iterations = 0;  ///< final N of Eq. (2) for the best hypothesis' inlier share
  int hypothesis_inliers = 0;   ///< inliers of the best hypothesis before the refit
};

/// Alg. 2 with the adaptive N of Eq. (2): draw 3 points, count points within t(r), keep the
/// plane with most inliers, recompute N from the best inlier share u, stop after N samples.
/// Non-finite points must not be passed. Deterministic for a given seed.
[[nodiscard]] RansacResult ransacPlane(std::span<const Point3f> points,
                                       const RansacOptions& options);

struct GroundResult {
  bool found = false;
  Plane plane;            ///< n.p + d = 0, n toward the sensor; valid when found
  int valid_points = 0;   ///< finite points in the cloud
  int sampled_points = 0; ///< points of the seeded subsample the estimate used
  int sampled_inliers = 0;///< of those, points within the ground band
  int iterations = 0;     ///< RANSAC samples drawn over all plane searches
  int candidates = 0;     ///< admissible planes compared before choosing the floor
  std::string reason;     ///< why no ground was found; empty when found
};

/// The floor of the scene. Beyond the paper: only planes whose normal is within
/// config.max_tilt_deg of config.up are admissible (walls are never the floor), several
/// admissible planes are extracted in turn, and the floor is the best supported of those with
/// (almost) no points below them (a table top or a box lid may hold more points, but the floor
/// lies under it). Hypotheses are drawn from points in
/// locally up-facing surface patches and scored on a seeded subsample, so the cost does not
/// depend on the cloud size and stays low when the floor is a small share of the points.
/// Each calling thread keeps the stage's working buffers (1-2 MB for config.refit_size
/// points) from call to call: allocated afresh, they were faulted in again every frame.
[[nodiscard]] GroundResult estimateGroundPlane(const CloudView& cloud, const GroundConfig& config);

/// The ground band half-width at point p: t(r) of GroundConfig.
[[nodiscard]] inline float groundBand(const GroundConfig& config, const Point3f& p) {
  return config.distance_threshold + config.noise_growth * p.squaredNorm();
}

}  // namespace gppc
