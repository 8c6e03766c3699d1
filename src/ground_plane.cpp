#include "gppc/ground_plane.hpp"

#include "ground_estimate.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

#include "lanes.hpp"
#include "plane_sides.hpp"
#include "point_stats.hpp"
#include "rng.hpp"
#include "rounding.hpp"

namespace gppc {

int ransacIterationCount(double p, double u, int m, int cap) {
  if (u <= 0.0) return cap;
  const double all_inliers = std::pow(std::min(u, 1.0), m);  // u^m of Eq. (1)
  if (all_inliers >= 1.0) return 1;
  const double n = std::log(1.0 - p) / std::log(1.0 - all_inliers);  // Eq. (2)
  if (!std::isfinite(n) || n >= cap) return cap;
  return std::max(1, static_cast<int>(std::ceil(n)));
}

namespace {

/// Orients n.p + d = 0 so that the origin (the sensor) is on the positive side.
std::optional<Plane> orientedPlane(Eigen::Vector3f normal, float offset) {
  const float norm = normal.norm();
  if (!(norm > 0.0f) || !std::isfinite(norm)) return std::nullopt;
  normal /= norm;
  offset /= norm;
  if (std::abs(offset) < 1e-4f) return std::nullopt;  // through the sensor: not a floor
  if (offset < 0.0f) {
    normal = -normal;
    offset = -offset;
  }
  return Plane{normal, offset};
}

}  // namespace

std::optional<Plane> planeThroughPoints(const Point3f& a, const Point3f& b, const Point3f& c) {
  const Eigen::Vector3f ab = b - a;
  const Eigen::Vector3f ac = c - a;
  const Eigen::Vector3f normal = ab.cross(ac);
  // Nearly collinear samples give a normal dominated by noise.
  if (normal.squaredNorm() < 1e-6f * ab.squaredNorm() * ac.squaredNorm() ||
      normal.squaredNorm() == 0.0f)
    return std::nullopt;
  const Eigen::Vector3f unit = normal.normalized();
  return orientedPlane(unit, -unit.dot(a));
}

namespace {

/// The total least squares plane of n points with this mean and scatter (the smallest principal
/// axis; none for fewer than 3 points or a degenerate set), and how far they spread along their
/// second principal axis, which a degenerate set still has.
struct PlaneFit {
  std::optional<Plane> plane;
  double second_variance = 0.0;  // second eigenvalue of the points' covariance [m^2]
};
PlaneFit planeOfScatter(const Eigen::Vector3d& mean, const Eigen::Matrix3d& scatter, std::size_t n) {
  PlaneFit fit;
  if (n < 3) return fit;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
  if (solver.info() != Eigen::Success) return fit;
  const Eigen::Vector3d ev = solver.eigenvalues();
  fit.second_variance = std::max(0.0, ev(1)) / static_cast<double>(n);
  if (ev(1) <= 1e-12 * std::max(1.0, ev(2))) return fit;  // collinear
  const Eigen::Vector3d normal = solver.eigenvectors().col(0);
  fit.plane = orientedPlane(normal.cast<float>(), static_cast<float>(-normal.dot(mean)));
  return fit;
}

}  // namespace

std::optional<Plane> fitPlaneLeastSquares(std::span<const Point3f> points) {
  if (points.size() < 3) return std::nullopt;
  const auto [mean, scatter] = detail::meanAndScatter(points);
  return planeOfScatter(mean, scatter, points.size()).plane;
}

RansacResult ransacPlane(std::span<const Point3f> points, const RansacOptions& options) {
  RansacResult result;
  const auto n = static_cast<std::uint32_t>(points.size());
  if (n < 3) return result;

  std::vector<float> band(n);
  for (std::uint32_t i = 0; i < n; ++i)
    band[i] = options.threshold + options.threshold_growth * points[i].squaredNorm();

  const float min_cos = std::cos(options.max_tilt_deg * static_cast<float>(M_PI) / 180.0f);
  Eigen::Vector3f up = Eigen::Vector3f::Zero();
  if (options.up) up = options.up->normalized();

  // The points within the band of a plane, four at a time: each lane is the scalar test
  // |signedDistance| < band operation for operation (see plane_sides.hpp), so the count is the
  // same, in a third of the instructions (the hypotheses' scoring is most of this function).
  static_assert(sizeof(Point3f) == 3 * sizeof(float));
  const float* xyz = points.data()->data();
  const auto inliersOf = [&](const Plane& plane) {
    const detail::Lanes nx = detail::broadcast(plane.normal.x()), ny = detail::broadcast(plane.normal.y());
    const detail::Lanes nz = detail::broadcast(plane.normal.z()), d = detail::broadcast(plane.offset);
    detail::LaneMask within{};
    std::uint32_t q = 0;
    for (; q + detail::kLanes <= n; q += detail::kLanes) {
      detail::Lanes x, y, z;
      detail::loadPoints(xyz + 3 * static_cast<std::size_t>(q), x, y, z);
      within -= detail::absOf((nx * x + (ny * y + nz * z)) + d) < detail::loadLanes(band.data() + q);
    }
    int count = within[0] + within[1] + within[2] + within[3];
    for (; q < n; ++q) count += std::abs(plane.signedDistance(points[q])) < band[q] ? 1 : 0;
    return count;
  };

  detail::Rng rng(options.seed);
  int required = options.max_iterations;  // N of Eq. (2), updated as u improves
  int best_count = 0;
  Plane best;
  int iteration = 0;
  for (; iteration < required; ++iteration) {
    const std::uint32_t i = rng.below(n);
    const std::uint32_t j = rng.below(n);
    const std::uint32_t k = rng.below(n);
    if (i == j || j == k || i == k) continue;
    const auto plane = planeThroughPoints(points[i], points[j], points[k]);
    if (!plane) continue;
    if (options.up && plane->normal.dot(up) < min_cos) continue;
    const int count = inliersOf(*plane);
    if (count > best_count) {
      best_count = count;
      best = *plane;
      required = ransacIterationCount(options.probability, static_cast<double>(count) / n, 3,
                                      options.max_iterations);
    }
  }
  result.iterations = iteration;
  result.required_iterations = required;
  result.hypothesis_inliers = best_count;
  if (best_count < 3) return result;

  // Least-squares refit on the inliers (twice: the refit plane gathers a cleaner set).
  std::vector<Point3f> inliers;
  for (int pass = 0; pass < 2; ++pass) {
    inliers.clear();
    for (std::uint32_t q = 0; q < n; ++q)
      if (std::abs(best.signedDistance(points[q])) < band[q]) inliers.push_back(points[q]);
    const auto refit = fitPlaneLeastSquares(inliers);
    if (!refit || (options.up && refit->normal.dot(up) < min_cos)) break;
    best = *refit;
  }
  result.found = true;
  result.plane = best;
  result.inliers = inliersOf(best);
  return result;
}

namespace {

/// A voxel's place in the box of occupied voxels, and the sample point in it.
struct VoxelEntry {
  std::uint64_t key;
  std::uint32_t index;
};

/// The stage's working buffers, kept by each thread from frame to frame: freed and taken again
/// every frame, glibc hands their 1-2 MB back to the system and the next frame faults them in
/// (about 200 page faults and 0.6 ms a VGA frame, a quarter of the stage).
struct GroundScratch {
  std::vector<Point3f> sample, pool, subset;
  std::vector<std::array<std::uint32_t, 3>> voxel;
  std::vector<VoxelEntry> entries, spare;
};

/// A seeded systematic subsample of the finite points, about `target` of them, into `sample`.
void subsampleFinite(std::span<const Point3f> points, int target, std::uint64_t seed, std::vector<Point3f>& sample) {
  const std::size_t n = points.size();
  const std::size_t step = std::max<std::size_t>(1, n / std::max(1, target));
  detail::Rng rng(seed ^ 0x5bd1e995u);
  const std::size_t phase = step > 1 ? rng.below(static_cast<std::uint32_t>(step)) : 0;
  sample.clear();
  sample.reserve(n / step + 1);
  for (std::size_t i = phase; i < n; i += step)
    if (isFinite(points[i])) sample.push_back(points[i]);
}

/// The finite points among `points`, four at a time without a branch; once `enough` are
/// counted, at least that many (the count stops at the end of a stretch of 4096 points). The
/// stretches go from the last point back: a camera's last rows see the floor nearest it, where
/// every point is finite, and its first rows may see nothing (on the paper16 VGA frame the
/// detector's count of 10,001 took 0.4 M fewer instructions so than front to back).
int countFinite(std::span<const Point3f> points, int enough = std::numeric_limits<int>::max()) {
  static_assert(sizeof(Point3f) == 3 * sizeof(float));
  const std::size_t n = points.size();
  const float* xyz = n ? points.data()->data() : nullptr;
  constexpr std::size_t kStretch = 4096;
  const std::size_t head = n % detail::kLanes;  // counted one by one, the rest four at a time
  int valid = 0;
  for (std::size_t k = 0; k < head; ++k) valid += isFinite(points[k]);
  for (std::size_t end = n; end > head && valid < enough;) {
    const std::size_t begin = end - head > kStretch ? end - kStretch : head;
    detail::LaneMask valid_lanes{};
    for (std::size_t k = begin; k < end; k += detail::kLanes) {
      detail::Lanes x, y, z;
      detail::loadPoints(xyz + 3 * k, x, y, z);
      valid_lanes -= detail::finiteLanes(x, y, z);  // a true comparison is -1
    }
    valid += valid_lanes[0] + valid_lanes[1] + valid_lanes[2] + valid_lanes[3];
    end = begin;
  }
  return valid;
}

/// Points whose surrounding voxel is a planar patch facing `up` within the tilt bound: the
/// floor is among them, walls and the sides of objects are not. This raises the inlier share
/// u of Eq. (2) from a few percent (office scenes) to tens of percent, so N stays small.
/// Into `selected`; `scratch`'s voxel buffers are reused.
void upFacingPoints(const std::vector<Point3f>& sample, float voxel_size, const Eigen::Vector3f& up,
                    float min_cos, GroundScratch& scratch, std::vector<Point3f>& selected) {
  // The points by voxel, and within a voxel by index: a stable radix sort of each voxel's
  // place in the box of occupied voxels (the order of the 21-bit voxel coordinates, x, then y,
  // then z). std::sort of the packed keys took a third of the ground stage on a LiDAR scan
  // (3.7 against 2.5 ms), and left the order within a voxel to the library.
  using Entry = VoxelEntry;
  const std::size_t n = sample.size();
  auto& voxel = scratch.voxel;
  voxel.resize(n);
  std::array<std::uint32_t, 3> lo{0x1FFFFF, 0x1FFFFF, 0x1FFFFF}, hi{0, 0, 0};
  const float inv = 1.0f / voxel_size;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f v = sample[i] * inv;
    for (int a = 0; a < 3; ++a) {
      const auto c = static_cast<std::uint32_t>((detail::floorToLong(v[a]) + (1 << 20)) & 0x1FFFFF);
      voxel[i][a] = c, lo[a] = std::min(lo[a], c), hi[a] = std::max(hi[a], c);
    }
  }
  auto& entries = scratch.entries;
  auto& spare = scratch.spare;
  entries.resize(n), spare.resize(n);
  std::uint64_t largest = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& c = voxel[i];
    const std::uint64_t key = (static_cast<std::uint64_t>(c[0] - lo[0]) * (hi[1] - lo[1] + 1) + (c[1] - lo[1])) *
                                  (hi[2] - lo[2] + 1) + (c[2] - lo[2]);
    entries[i] = {key, static_cast<std::uint32_t>(i)};
    largest = std::max(largest, key);
  }
  constexpr int kDigit = 11;
  std::vector<std::uint32_t> count(std::size_t{1} << kDigit);
  for (int shift = 0; shift < 64 && (largest >> shift) > 0; shift += kDigit) {
    std::fill(count.begin(), count.end(), 0u);
    const auto digit = [shift](const Entry& e) { return (e.key >> shift) & ((1u << kDigit) - 1); };
    for (const Entry& e : entries) ++count[digit(e)];
    std::uint32_t at = 0;
    for (auto& c : count) at += std::exchange(c, at);
    for (const Entry& e : entries) spare[count[digit(e)]++] = e;
    entries.swap(spare);
  }

  selected.clear();
  for (std::size_t begin = 0; begin < entries.size();) {
    std::size_t end = begin;
    while (end < entries.size() && entries[end].key == entries[begin].key) ++end;
    if (end - begin >= 6) {
      Eigen::Vector3f mean = Eigen::Vector3f::Zero();
      for (std::size_t e = begin; e < end; ++e) mean += sample[entries[e].index];
      mean /= static_cast<float>(end - begin);
      // The upper triangle as six running sums (the same products in the same order as adding
      // q q^T, whose 3x3 temporary the compiler kept in memory: the voxels' main cost).
      double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
      for (std::size_t e = begin; e < end; ++e) {
        const Eigen::Vector3d q = (sample[entries[e].index] - mean).cast<double>();
        xx += q.x() * q.x(), xy += q.x() * q.y(), xz += q.x() * q.z();
        yy += q.y() * q.y(), yz += q.y() * q.z(), zz += q.z() * q.z();
      }
      Eigen::Matrix3d cov;
      cov << xx, xy, xz, xy, yy, yz, xz, yz, zz;
      // The closed-form 3x3 solution (as PCL's normal estimation uses), in double: the iterative
      // solver took most of the ground stage's time on a VGA frame (about 4 us per voxel).
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
      solver.computeDirect(cov);
      const Eigen::Vector3d ev = solver.eigenvalues();
      // A surface patch: spread in two directions, thin in the third.
      const bool surface = ev(1) > 0.05 * ev(2) && ev(0) < 0.1 * ev(1);
      if (surface && std::abs(solver.eigenvectors().col(0).cast<float>().dot(up)) >= min_cos)
        for (std::size_t e = begin; e < end; ++e) selected.push_back(sample[entries[e].index]);
    }
    begin = end;
  }
}

/// A seeded uniform random subset of `target` of the points (all of them if fewer), into `subset`.
void seededSubset(const std::vector<Point3f>& points, int target, std::uint64_t seed,
                  std::vector<Point3f>& subset) {
  subset.assign(points.begin(), points.end());
  if (static_cast<int>(points.size()) <= target) return;
  detail::Rng rng(seed);
  // Partial Fisher-Yates: the first `target` entries become a uniform random subset.
  for (int i = 0; i < target; ++i) {
    const auto j = i + rng.below(static_cast<std::uint32_t>(subset.size() - i));
    std::swap(subset[i], subset[j]);
  }
  subset.resize(target);
}

}  // namespace

namespace detail {

GroundEstimate estimateGround(const CloudView& cloud, const GroundConfig& config, bool count_finite_points) {
  GroundEstimate estimate;
  GroundResult& result = estimate.result;
  thread_local GroundScratch scratch;
  std::vector<Point3f>& sample = scratch.sample;
  subsampleFinite(cloud.points, config.refit_size, config.seed, sample);
  result.sampled_points = static_cast<int>(sample.size());
  // The support needed below depends on the finite points' count only while it is under
  // min_ground_points / min_ground_fraction (then the absolute count, scaled, is the larger
  // term): past that, the count can stop, and the detector's next pass, which reads every point
  // anyway, gives the whole of it. On a VGA frame the count is a pass over 3.7 MB of points.
  const double fraction_term = config.min_ground_fraction * static_cast<double>(sample.size());
  const double past = std::ceil(config.min_ground_points / std::max(1e-9, static_cast<double>(config.min_ground_fraction))) + 1.0;
  const int enough = count_finite_points || past >= std::numeric_limits<int>::max() ? std::numeric_limits<int>::max()
                                                                                   : static_cast<int>(past);
  result.valid_points = countFinite(cloud.points, enough);
  // A count stopped early is a lower bound c of the whole count v: the absolute term with v is
  // at most the term with c (rounding keeps the order), so if that is under the fraction term,
  // the support is the fraction term's whatever v is.
  const auto absolute_term = [&](int valid) {
    return config.min_ground_points * (static_cast<double>(sample.size()) / valid);
  };
  estimate.finite_counted = result.valid_points < enough;
  if (!estimate.finite_counted && !(absolute_term(result.valid_points) <= fraction_term))
    result.valid_points = countFinite(cloud.points), estimate.finite_counted = true;
  // A result without a floor is returned with its count whole (the detector has no next pass).
  const auto failed = [&](const char* reason) {
    if (!estimate.finite_counted) result.valid_points = countFinite(cloud.points), estimate.finite_counted = true;
    result.reason = reason;
    return estimate;
  };
  if (result.valid_points == 0) return failed("the cloud has no finite points");
  if (sample.size() < 3) return failed("too few finite points for a plane");
  const Eigen::Vector3f up = Eigen::Vector3f(config.up[0], config.up[1], config.up[2]).normalized();
  const float min_cos = std::cos(config.max_tilt_deg * static_cast<float>(M_PI) / 180.0f);

  // The refits' sums are taken about a point of the cloud (see detail::Moments3).
  const Eigen::Vector3d origin = sample.front().cast<double>();
  std::vector<Point3f>& pool = scratch.pool;
  upFacingPoints(sample, config.normal_voxel_size, up, min_cos, scratch, pool);
  // Sparse scans (a far LiDAR ring) may leave no patch dense enough; fall back to all points.
  if (pool.size() < 50) pool = sample;

  // Support needed, in sample points: the share of valid points, and the absolute count scaled
  // by the sampling ratio.
  const int min_support =
      std::max(3, static_cast<int>(std::ceil(std::max(fraction_term, absolute_term(result.valid_points)))));

  struct Candidate {
    Plane plane;
    int support;
    int below;  // sample points under it by more than three ground bands
  };
  std::vector<Candidate> candidates;
  for (int k = 0; k < config.max_planes && pool.size() >= 3; ++k) {
    RansacOptions options;
    options.threshold = config.distance_threshold;
    options.threshold_growth = config.noise_growth;
    options.probability = config.probability;
    options.max_iterations = config.max_iterations;
    options.up = up;
    options.max_tilt_deg = config.max_tilt_deg;
    options.seed = config.seed + 7919u * static_cast<std::uint64_t>(k + 1);
    seededSubset(pool, config.sample_size, options.seed, scratch.subset);
    const auto hypothesis = ransacPlane(scratch.subset, options);
    result.iterations += hypothesis.iterations;
    if (!hypothesis.found) break;

    // Refit on the whole sample, so the plane uses every floor point and not only the pool.
    // The inliers go straight into their sums (one pass over the sample a refit).
    Plane plane = hypothesis.plane;
    std::size_t support = 0;
    double second_variance = 0.0;  // of the last pass's inliers
    for (int pass = 0; pass < 2; ++pass) {
      detail::Moments3 inliers(origin);
      detail::forEachPointWhere(sample, detail::HeightAndBand(plane, config), detail::kWithinBand,
                                [&](std::size_t i) { inliers.add(sample[i]); });
      support = inliers.count();
      second_variance = 0.0;
      if (support < 3) continue;
      const auto [mean, scatter] = inliers.meanAndScatter();
      const PlaneFit refit = planeOfScatter(mean, scatter, support);
      second_variance = refit.second_variance;
      if (refit.plane && refit.plane->normal.dot(up) >= min_cos) plane = *refit.plane;
    }
    if (static_cast<int>(support) < min_support) break;
    // A floor is a surface: its inliers spread in two directions (second principal standard
    // deviation at least 10 cm). A plane that only slices through a wall (or another steep
    // surface) at an admissible angle gathers a strip.
    const bool strip = !(std::sqrt(second_variance) >= 0.1);
    // The pool without the points within two bands of the plane, in order (in place: the
    // i-th point kept goes to a slot at most i).
    std::size_t kept = 0;
    detail::forEachPointWhere(pool, detail::HeightAndBand(plane, config), detail::kBeyondTwoBands,
                              [&](std::size_t i) { pool[kept++] = pool[i]; });
    pool.resize(kept);
    if (strip) continue;
    // The floor has nothing under it: count sample points clearly below this plane.
    int below = 0;
    detail::forEachPointWhere(sample, detail::HeightAndBand(plane, config), detail::kUnderThreeBands,
                              [&](std::size_t) { ++below; });
    candidates.push_back({plane, static_cast<int>(support), below});
    // The next search runs on the points this plane does not explain (removed above).
  }
  result.candidates = static_cast<int>(candidates.size());
  if (candidates.empty()) return failed("no plane within the tilt bound has enough support");
  // Among the planes with (almost) nothing below them, the best supported is the floor: a
  // table top or a box lid has the floor under it, and a plane through a body has the floor
  // around and under it. The tolerance absorbs noise and the odd point under a glossy floor.
  const int least_below = std::min_element(candidates.begin(), candidates.end(),
                                           [](const Candidate& a, const Candidate& b) {
                                             return a.below < b.below;
                                           })->below;
  const int tolerance = least_below + std::max(3, static_cast<int>(0.005 * sample.size()));
  const auto floor = std::max_element(
      candidates.begin(), candidates.end(), [&](const Candidate& a, const Candidate& b) {
        const bool a_ok = a.below <= tolerance, b_ok = b.below <= tolerance;
        if (a_ok != b_ok) return b_ok;
        return a.support < b.support;
      });
  result.found = true;
  result.plane = floor->plane;
  result.sampled_inliers = floor->support;
  return estimate;
}

}  // namespace detail

GroundResult estimateGroundPlane(const CloudView& cloud, const GroundConfig& config) {
  return detail::estimateGround(cloud, config, true).result;
}

}  // namespace gppc
