#include "rasterize_above_ground.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <optional>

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
  // Ordered comparisons are false on NaN, so a point with a NaN coordinate fails both (its h is
  // NaN), and one with an infinite coordinate fails the range (its u^2 + v^2 is inf or NaN, and
  // max_range2 is finite): no separate test of finiteness, and a finite point's tests are the
  // complements of the scalar code's.
  const LaneMask kept = (r.h >= -band) & (r.u * r.u + r.v * r.v <= c.max_range2);
  r.floor = kept & (r.h < band);
  r.above = kept & ~(r.h < band) & ~(r.h < c.min_h) & (r.h <= c.max_h);
  return r;
}

/// Where pass() marks cells: arrays of `width` cells a row whose cell (0, 0) is the lattice
/// cell (col0, row0).
struct Target {
  std::uint8_t* occupied;
  std::uint8_t* seen;
  float* max_height;
  int col0, row0, width;
};

/// What pass() counts.
struct PassCounts {
  int ground_inliers = 0;  // points within the ground band
  int finite = 0;          // points with three finite coordinates
};

/// One pass over the cloud: the floor and finite points counted, with kBounds the lattice cells of the floor and
/// obstacle points, and with kMark their marks in the target: a floor point marks its cell
/// seen, an obstacle its cell occupied and its height. The kept lanes' cells are inside the
/// target (the caller sizes it); the others (NaN, far away) take lattice cell (0, 0), so that
/// no lane converts a value an int cannot hold, and mark nothing.
template <bool kBounds, bool kMark>
std::pair<CellBounds, PassCounts> pass(const CloudView& cloud, const Coefficients& c, float inv_cell,
                                       const Target& to) {
  const Lanes inv = broadcast(inv_cell);
  const Lanes none_lo = broadcast(std::numeric_limits<float>::max());
  const Lanes none_hi = broadcast(std::numeric_limits<float>::lowest());
  // The bounds of u / cell before the floor (the least floor is the floor of the least).
  Lanes lo_c = none_lo, lo_r = none_lo, hi_c = none_hi, hi_r = none_hi;
  LaneMask floor_count{}, finite_count{};
  const LaneMask col0 = LaneMask{} + to.col0, row0 = LaneMask{} + to.row0;
  static_assert(sizeof(Point3f) == 3 * sizeof(float));
  const float* xyz = cloud.points.empty() ? nullptr : cloud.points.data()->data();
  forEachFourPoints(xyz, cloud.points.size(), [&](Lanes x, Lanes y, Lanes z, std::size_t) {
    const Classified p = classify(x, y, z, c);
    const LaneMask kept = p.floor | p.above;
    floor_count -= p.floor;  // a true lane is -1
    finite_count -= finiteLanes(x, y, z);  // the padding's NaN points are not
    if constexpr (kMark) {
      if (laneBits(kept) == 0) return;
    }
    const Lanes col = (kept ? p.u : Lanes{}) * inv, row = (kept ? p.v : Lanes{}) * inv;
    if constexpr (kBounds) {
      // A dropped lane as all ones, a NaN, which minOf and maxOf pass over (their comparison is
      // false on it, and they keep the bound).
      const LaneMask dropped = ~kept;
      const Lanes kept_col = reinterpret_cast<Lanes>(reinterpret_cast<LaneMask>(col) | dropped);
      const Lanes kept_row = reinterpret_cast<Lanes>(reinterpret_cast<LaneMask>(row) | dropped);
      lo_c = minOf(lo_c, kept_col), hi_c = maxOf(hi_c, kept_col);
      lo_r = minOf(lo_r, kept_row), hi_r = maxOf(hi_r, kept_row);
    }
    if constexpr (kMark) {
      const LaneMask at_col = floorOfLanes(col) - col0;
      const LaneMask at_row = floorOfLanes(row) - row0;
      const LaneMask cell = at_row * to.width + at_col;  // under 2^26 cells: no overflow
      const int floor_bits = laneBits(p.floor), above_bits = laneBits(p.above);
      for (int j = 0; j < kLanes; ++j) {
        const auto i = static_cast<std::size_t>(cell[j]);
        if (floor_bits >> j & 1) {
          to.seen[i] = 1;
        } else if (above_bits >> j & 1) {
          to.occupied[i] = 1;
          to.max_height[i] = std::max(to.max_height[i], p.h[j]);
        }
      }
    }
  });
  CellBounds b;
  PassCounts counts;
  for (int j = 0; j < kLanes; ++j) {
    b.lo_c = std::min(b.lo_c, lo_c[j]), b.hi_c = std::max(b.hi_c, hi_c[j]);
    b.lo_r = std::min(b.lo_r, lo_r[j]), b.hi_r = std::max(b.hi_r, hi_r[j]);
    counts.ground_inliers += floor_count[j], counts.finite += finite_count[j];
  }
  if (!b.empty()) {
    b.lo_c = std::floor(b.lo_c), b.hi_c = std::floor(b.hi_c);
    b.lo_r = std::floor(b.lo_r), b.hi_r = std::floor(b.hi_r);
  }
  return {b, counts};
}

/// free = seen and not occupied, sixteen cells at a time (a LiDAR's grid has over a million).
void freeWhereSeen(std::uint8_t* seen, const std::uint8_t* occupied, std::size_t cells) {
  std::size_t i = 0;
  for (; i + kByteLanes <= cells; i += kByteLanes)
    storeBytes(seen + i, loadBytes(seen + i) & (loadBytes(occupied + i) ^ 1));
  for (; i < cells; ++i) seen[i] &= occupied[i] ^ 1u;
}

/// Every lattice cell within max_range of the foot, all empty between calls, kept by each
/// thread: one pass marks the cells of a frame in it without knowing the grid's extent, which
/// is then copied out and cleared. At most kCanvasCells cells (with the default 10 m range and
/// 2 cm cells, a million: 6 MB a thread).
///
/// What the copy and the clear cost follows the grid's cells, what the first pass saves the
/// cloud's points: a paper16 frame, a grid of 28,000 cells for 307,200 points, 2.17 -> 1.53 ms
/// for the stage; a 128-beam scan, 1.27 million cells for 62,500 returns, 1.16 -> 1.70 ms
/// (least of 160 frames each). So the canvas is used when the grid of the thread's previous
/// frame had no more cells than the cloud has points, and on a thread's first frame when the
/// cloud is organized (a camera's, whose view spans a small grid). Either way the grid is the
/// same.
struct Canvas {
  int reach = -1;  // lattice cells -reach..reach on each axis
  int width = 0;
  // Zeroed by calloc: the system's zero pages, touched only where a frame marks cells (a
  // vector's zeros write every page: 5 ms on the first frame of a VGA camera's thread).
  struct Free {
    void operator()(void* p) const { std::free(p); }
  };
  std::unique_ptr<std::uint8_t[], Free> occupied, seen;
  std::unique_ptr<float[], Free> max_height;
};
constexpr double kCanvasCells = 4.0e6;

/// The lattice cells a canvas for the range and cell reaches on each side of the foot, or 0
/// when it would have more than kCanvasCells.
int canvasReach(float max_range, float inv_cell) {
  // |u| <= max_range for a kept point, so |latticeCell(u)| <= ceil(max_range / cell) but for
  // roundings; two cells more for them and for the grid's padding cell.
  const double reach = std::ceil(static_cast<double>(max_range) * inv_cell) + 2.0;
  return std::pow(2.0 * reach + 1.0, 2.0) <= kCanvasCells ? static_cast<int>(reach) : 0;
}

/// This thread's canvas, `reach` cells each way (of canvasReach()), all empty.
Canvas& canvasOf(int reach) {
  thread_local Canvas canvas;
  if (canvas.reach != reach) {
    canvas.reach = reach;
    canvas.width = 2 * canvas.reach + 1;
    const std::size_t cells = static_cast<std::size_t>(canvas.width) * canvas.width;
    const auto zeros = [cells](std::size_t size) {
      void* p = std::calloc(cells, size);
      if (!p) throw std::bad_alloc();
      return p;
    };
    canvas.occupied.reset(static_cast<std::uint8_t*>(zeros(1)));
    canvas.seen.reset(static_cast<std::uint8_t*>(zeros(1)));
    canvas.max_height.reset(static_cast<float*>(zeros(sizeof(float))));  // all bits 0 is 0.0f
  }
  return canvas;
}

/// Pass 1 finds the extent, pass 2 marks the grid itself.
GridMap inTwoPasses(const CloudView& cloud, const Coefficients& c, float inv_cell,
                    const GridConfig& config, float sensor_height, PassCounts& counts) {
  const auto [bounds, first_counts] = pass<true, false>(cloud, c, inv_cell, Target{});
  counts = first_counts;
  GridMap g = gridSpanning(bounds, config, sensor_height);
  if (g.occupied.empty()) return g;
  pass<false, true>(cloud, c, inv_cell,
                    Target{g.occupied.data(), g.free.data(), g.max_height.data(),
                           bounds.firstCol(), bounds.firstRow(), g.cols});
  freeWhereSeen(g.free.data(), g.occupied.data(), g.free.size());
  return g;
}

/// One pass into the canvas, then the grid's cells copied out of it and cleared.
GridMap throughCanvas(const CloudView& cloud, const Coefficients& c, float inv_cell,
                      const GridConfig& config, float sensor_height, Canvas& canvas,
                      PassCounts& counts) {
  const int reach = canvas.reach, width = canvas.width;
  const auto [bounds, pass_counts] =
      pass<true, true>(cloud, c, inv_cell,
                       Target{canvas.occupied.get(), canvas.seen.get(), canvas.max_height.get(),
                              -reach, -reach, width});
  counts = pass_counts;
  if (bounds.empty()) return gridSpanning(bounds, config, sensor_height);
  // Canvas index of lattice cell (col, row).
  const auto canvasAt = [&](int col, int row) {
    return static_cast<std::size_t>(row + reach) * width + static_cast<std::size_t>(col + reach);
  };
  // The marked cells cleared on the way out, whatever happens: the next frame needs the canvas
  // empty.
  struct ClearOnExit {
    Canvas& of;
    std::size_t first, length;
    int count;
    ~ClearOnExit() {
      for (int r = 0; r < count; ++r) {
        const std::size_t at = first + static_cast<std::size_t>(r) * static_cast<std::size_t>(of.width);
        std::memset(of.occupied.get() + at, 0, length);
        std::memset(of.seen.get() + at, 0, length);
        std::memset(of.max_height.get() + at, 0, length * sizeof(float));
      }
    }
  } clear{canvas, canvasAt(static_cast<int>(bounds.lo_c), static_cast<int>(bounds.lo_r)),
          static_cast<std::size_t>(bounds.hi_c - bounds.lo_c) + 1, static_cast<int>(bounds.hi_r - bounds.lo_r) + 1};
  // gridSpanning's grid, its cells (the marked ones and the padding around them) from the
  // canvas instead of zeros.
  GridMap g = gridLayout(bounds, config, sensor_height);
  const int col0 = bounds.firstCol(), row0 = bounds.firstRow(), cols = g.cols, rows = g.rows;
  const std::size_t cells = static_cast<std::size_t>(cols) * rows;
  g.occupied.reserve(cells), g.free.reserve(cells), g.max_height.reserve(cells);
  for (int r = 0; r < rows; ++r) {
    const auto at = static_cast<std::ptrdiff_t>(canvasAt(col0, row0 + r));
    g.occupied.insert(g.occupied.end(), canvas.occupied.get() + at, canvas.occupied.get() + at + cols);
    g.free.insert(g.free.end(), canvas.seen.get() + at, canvas.seen.get() + at + cols);
    g.max_height.insert(g.max_height.end(), canvas.max_height.get() + at, canvas.max_height.get() + at + cols);
  }
  freeWhereSeen(g.free.data(), g.occupied.data(), cells);
  return g;
}

}  // namespace

RasterizedGround rasterizeAboveGround(const CloudView& cloud, const Plane& plane,
                                      const GroundConfig& ground,
                                      const ProjectionConfig& projection, const GridConfig& grid,
                                      RasterWay way) {
  RasterizedGround result;
  result.frame = GroundFrame::fromPlane(plane);
  const Coefficients c(result.frame, ground, projection, grid.max_range);
  const float inv_cell = inverseCellSize(grid);
  // The way, by the thread's previous grid (see Canvas).
  thread_local std::optional<std::size_t> last_cells;
  const int reach = canvasReach(grid.max_range, inv_cell);
  const bool auto_one_pass = last_cells ? *last_cells <= cloud.points.size() : cloud.organized();
  PassCounts counts;
  if (reach > 0 && (way == RasterWay::kCanvas || (way == RasterWay::kAuto && auto_one_pass)))
    result.grid = throughCanvas(cloud, c, inv_cell, grid, plane.offset, canvasOf(reach), counts);
  else
    result.grid = inTwoPasses(cloud, c, inv_cell, grid, plane.offset, counts);
  result.ground_inliers = counts.ground_inliers;
  result.finite_points = counts.finite;
  last_cells = static_cast<std::size_t>(result.grid.cols) * result.grid.rows;
  return result;
}

}  // namespace gppc::detail
