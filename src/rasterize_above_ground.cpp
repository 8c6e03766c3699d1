#include "rasterize_above_ground.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include "grid_bounds.hpp"
#include "lanes.hpp"

namespace gppc::detail {

namespace {

/// The constants of projectAboveGround's per-point arithmetic, one per lane.
struct Coefficients {
  Lanes nx, ny, nz, d;      // the plane
  Lanes ox, oy, oz;         // the frame's origin
  Lanes ux, uy, uz;         // its u axis
  Lanes vx, vy, vz;         // its v axis
  Lanes threshold, growth;  // the ground band t + g r^2
  Lanes min_h, max_h, max_range2;

  Coefficients(const GroundFrame& f, const GroundConfig& ground, const ProjectionConfig& projection,
               float max_range)
      : nx(broadcast(f.plane.normal.x())), ny(broadcast(f.plane.normal.y())),
        nz(broadcast(f.plane.normal.z())), d(broadcast(f.plane.offset)),
        ox(broadcast(f.origin.x())), oy(broadcast(f.origin.y())), oz(broadcast(f.origin.z())),
        ux(broadcast(f.axis_u.x())), uy(broadcast(f.axis_u.y())), uz(broadcast(f.axis_u.z())),
        vx(broadcast(f.axis_v.x())), vy(broadcast(f.axis_v.y())), vz(broadcast(f.axis_v.z())),
        threshold(broadcast(ground.distance_threshold)), growth(broadcast(ground.noise_growth)),
        min_h(broadcast(projection.min_height)), max_h(broadcast(projection.max_height)),
        max_range2(broadcast(max_range * max_range)) {}
};

/// Four points as projectAboveGround sees them: height, plane coordinates, and which are
/// floor and which obstacles (the rest are dropped).
struct Classified {
  Lanes h, u, v;
  LaneMask floor, above;
};

/// projectAboveGround's tests on four points. Each quantity is the scalar code's, operation
/// for operation (Eigen 3.4 sums a 3-vector's dot product as a0 b0 + (a1 b1 + a2 b2)), so the
/// lanes agree with it to the bit and the same points land in the same cells; the
/// RasterizeAboveGround tests compare the grids exactly and would catch another order.
[[gnu::always_inline]] inline Classified classify(Lanes x, Lanes y, Lanes z, const Coefficients& c) {
  Classified r;
  r.h = (c.nx * x + (c.ny * y + c.nz * z)) + c.d;                  // Plane::signedDistance
  const Lanes band = c.threshold + c.growth * (x * x + (y * y + z * z));  // groundBand
  const Lanes qx = x - c.ox, qy = y - c.oy, qz = z - c.oz;                 // GroundFrame::toPlane
  r.u = c.ux * qx + (c.uy * qy + c.uz * qz);
  r.v = c.vx * qx + (c.vy * qy + c.vz * qz);
  const LaneMask kept = finiteLanes(x, y, z) & ~(r.h < -band) & ~(r.u * r.u + r.v * r.v > c.max_range2);
  r.floor = kept & (r.h < band);
  r.above = kept & ~(r.h < band) & ~(r.h < c.min_h) & (r.h <= c.max_h);
  return r;
}

/// Calls visit(x, y, z) for every four points of the cloud in order; the last block is padded
/// with NaN points, which no test keeps.
template <class Visit>
void forEachFour(const CloudView& cloud, Visit&& visit) {
  static_assert(sizeof(Point3f) == 3 * sizeof(float));
  const std::size_t n = cloud.points.size();
  const float* xyz = n ? cloud.points.data()->data() : nullptr;
  std::size_t k = 0;
  Lanes x, y, z;
  for (; k + kLanes <= n; k += kLanes) {
    loadPoints(xyz + 3 * k, x, y, z);
    visit(x, y, z);
  }
  if (k == n) return;
  std::array<float, 3 * kLanes> tail;
  tail.fill(std::numeric_limits<float>::quiet_NaN());
  std::copy(xyz + 3 * k, xyz + 3 * n, tail.begin());
  loadPoints(tail.data(), x, y, z);
  visit(x, y, z);
}

}  // namespace

RasterizedGround rasterizeAboveGround(const CloudView& cloud, const Plane& plane,
                                      const GroundConfig& ground,
                                      const ProjectionConfig& projection, const GridConfig& grid) {
  RasterizedGround result;
  result.frame = GroundFrame::fromPlane(plane);
  const Coefficients c(result.frame, ground, projection, grid.max_range);

  // Pass 1: the extent of the kept points (buildGridMap's bounds) and the floor count.
  const Lanes none_lo = broadcast(std::numeric_limits<float>::max());
  const Lanes none_hi = broadcast(std::numeric_limits<float>::lowest());
  Lanes lo_u = none_lo, lo_v = none_lo, hi_u = none_hi, hi_v = none_hi;
  LaneMask floor_count{};
  forEachFour(cloud, [&](Lanes x, Lanes y, Lanes z) {
    const Classified p = classify(x, y, z, c);
    const LaneMask kept = p.floor | p.above;
    lo_u = minOf(lo_u, kept ? p.u : none_lo), hi_u = maxOf(hi_u, kept ? p.u : none_hi);
    lo_v = minOf(lo_v, kept ? p.v : none_lo), hi_v = maxOf(hi_v, kept ? p.v : none_hi);
    floor_count -= p.floor;  // a true lane is -1
  });
  result.ground_inliers = floor_count[0] + floor_count[1] + floor_count[2] + floor_count[3];
  GridBounds b;
  for (int j = 0; j < kLanes; ++j) {
    b.lo_u = std::min(b.lo_u, lo_u[j]), b.hi_u = std::max(b.hi_u, hi_u[j]);
    b.lo_v = std::min(b.lo_v, lo_v[j]), b.hi_v = std::max(b.hi_v, hi_v[j]);
  }
  result.grid = gridSpanning(b, grid, plane.offset);
  GridMap& g = result.grid;
  if (g.occupied.empty()) return result;

  // Pass 2: the cells. A floor point marks its cell seen; once every point is in, a seen cell
  // without an obstacle is free, as buildGridMap has it.
  const Lanes inv = broadcast(1.0f / g.cell_size);
  const Lanes origin_u = broadcast(g.origin_u), origin_v = broadcast(g.origin_v);
  const LaneMask last_col = LaneMask{} + (g.cols - 1), last_row = LaneMask{} + (g.rows - 1);
  const auto clamp = [](LaneMask i, LaneMask hi) {
    i = i < LaneMask{} ? LaneMask{} : i;
    return i > hi ? hi : i;
  };
  std::uint8_t* const occupied = g.occupied.data();
  std::uint8_t* const seen = g.free.data();
  float* const max_height = g.max_height.data();
  const int cols = g.cols;
  forEachFour(cloud, [&](Lanes x, Lanes y, Lanes z) {
    const Classified p = classify(x, y, z, c);
    const int floor_bits = laneBits(p.floor), above_bits = laneBits(p.above);
    if ((floor_bits | above_bits) == 0) return;
    // buildGridMap's cell: truncation toward zero, then the clamp to the grid. The lanes kept
    // are within the grid's extent; the others (NaN, far away) convert from the corner, so
    // that no lane converts a value an int cannot hold.
    const LaneMask kept = p.floor | p.above;
    const Lanes u = kept ? p.u : origin_u, v = kept ? p.v : origin_v;
    const LaneMask col = clamp(__builtin_convertvector((u - origin_u) * inv, LaneMask), last_col);
    const LaneMask row = clamp(__builtin_convertvector((v - origin_v) * inv, LaneMask), last_row);
    const LaneMask cell = row * cols + col;  // under 2^26 cells (gridSpanning): no overflow
    for (int j = 0; j < kLanes; ++j) {
      const auto i = static_cast<std::size_t>(cell[j]);
      if (floor_bits >> j & 1) {
        seen[i] = 1;
      } else if (above_bits >> j & 1) {
        occupied[i] = 1;
        max_height[i] = std::max(max_height[i], p.h[j]);
      }
    }
  });
  // Sixteen cells at a time (a LiDAR's grid has over a million): seen and not occupied.
  using Bytes = std::uint8_t __attribute__((vector_size(16)));
  const std::size_t cells = g.free.size();
  std::size_t i = 0;
  for (; i + sizeof(Bytes) <= cells; i += sizeof(Bytes)) {
    Bytes s, o;
    std::memcpy(&s, seen + i, sizeof s);
    std::memcpy(&o, occupied + i, sizeof o);
    s &= o ^ 1;
    std::memcpy(seen + i, &s, sizeof s);
  }
  for (; i < cells; ++i) seen[i] &= occupied[i] ^ 1u;
  return result;
}

}  // namespace gppc::detail
