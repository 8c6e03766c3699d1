#include "rasterize_above_ground.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <optional>

#include "cpu_features.hpp"
#include "grid_bounds.hpp"
#include "lanes.hpp"
#include "raster_pass.hpp"

#define GPPC_RASTER_KERNEL_NS baseline
#include "raster_kernel.hpp"

namespace gppc::detail {

namespace {

/// What the pass counts.
struct PassCounts {
  int ground_inliers = 0;  // points within the ground band
  int finite = 0;          // points with three finite coordinates
};

/// The baseline lanes: four floats (SSE2 on x86-64, NEON on ARM).
struct Lanes4 {
  static constexpr int kWidth = kLanes;
  using F = Lanes;
  using I = LaneMask;
  [[gnu::always_inline]] static void load(const float* xyz, F& x, F& y, F& z) { loadPoints(xyz, x, y, z); }
  [[gnu::always_inline]] static int bits(I m) { return laneBits(m); }
};

/// The pass's constants for the frame, the band, the kept heights and range, and the cell.
RasterScalars scalarsOf(const GroundFrame& f, const GroundConfig& ground, const ProjectionConfig& projection,
                        float max_range, float inv_cell) {
  return {f.plane.normal.x(), f.plane.normal.y(), f.plane.normal.z(), f.plane.offset,
          f.origin.x(),       f.origin.y(),       f.origin.z(),
          f.axis_u.x(),       f.axis_u.y(),       f.axis_u.z(),
          f.axis_v.x(),       f.axis_v.y(),       f.axis_v.z(),
          ground.distance_threshold, ground.noise_growth,
          projection.min_height, projection.max_height, max_range * max_range, inv_cell};
}

/// The per-point pass of raster_kernel.hpp over the cloud, by the instruction set asked for,
/// and its bounds as lattice cells.
struct Pass {
  const CloudView& cloud;
  RasterScalars scalars;
  bool avx2;

  template <bool kBounds, bool kMark>
  std::pair<CellBounds, PassCounts> run(const RasterTarget& to) const {
    static_assert(sizeof(Point3f) == 3 * sizeof(float));
    const float* xyz = cloud.points.empty() ? nullptr : cloud.points.data()->data();
    RasterPassResult r;
#if defined(GPPC_AVX2_KERNELS)
    if (avx2) rasterPassAvx2(xyz, cloud.points.size(), scalars, to, kBounds, kMark, r);
    else
#endif
      if (kMark && to.obstacles) baseline::pass<Lanes4, kBounds, kMark, kMark>(xyz, cloud.points.size(), scalars, to, r);
      else baseline::pass<Lanes4, kBounds, kMark, false>(xyz, cloud.points.size(), scalars, to, r);
    CellBounds b;
    if (r.lo_c <= r.hi_c) {
      b.lo_c = std::floor(r.lo_c), b.hi_c = std::floor(r.hi_c);
      b.lo_r = std::floor(r.lo_r), b.hi_r = std::floor(r.hi_r);
    }
    return {b, PassCounts{r.ground_inliers, r.finite}};
  }
};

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
GridMap inTwoPasses(const Pass& pass, const GridConfig& config, float sensor_height, std::uint8_t* obstacles,
                    PassCounts& counts) {
  const auto [bounds, first_counts] = pass.run<true, false>(RasterTarget{});
  counts = first_counts;
  GridMap g = gridSpanning(bounds, config, sensor_height);
  if (g.occupied.empty()) {
    // No point kept, so none is an obstacle.
    if (obstacles) std::memset(obstacles, 0, (pass.cloud.points.size() + 7) / 8);
    return g;
  }
  pass.run<false, true>(RasterTarget{g.occupied.data(), g.free.data(), g.max_height.data(),
                           bounds.firstCol(), bounds.firstRow(), g.cols, obstacles});
  freeWhereSeen(g.free.data(), g.occupied.data(), g.free.size());
  return g;
}

/// One pass into the canvas, then the grid's cells copied out of it and cleared.
GridMap throughCanvas(const Pass& pass, const GridConfig& config, float sensor_height, Canvas& canvas,
                      std::uint8_t* obstacles, PassCounts& counts) {
  const int reach = canvas.reach, width = canvas.width;
  const auto [bounds, pass_counts] =
      pass.run<true, true>(RasterTarget{canvas.occupied.get(), canvas.seen.get(), canvas.max_height.get(),
                              -reach, -reach, width, obstacles});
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
                                      RasterWay way, bool allow_avx2, std::uint8_t* obstacles) {
  RasterizedGround result;
  result.frame = GroundFrame::fromPlane(plane);
  const float inv_cell = inverseCellSize(grid);
  const Pass pass{cloud, scalarsOf(result.frame, ground, projection, grid.max_range, inv_cell),
                  allow_avx2 && avx2Available()};
  // The way, by the thread's previous grid (see Canvas).
  thread_local std::optional<std::size_t> last_cells;
  const int reach = canvasReach(grid.max_range, inv_cell);
  const bool auto_one_pass = last_cells ? *last_cells <= cloud.points.size() : cloud.organized();
  PassCounts counts;
  if (reach > 0 && (way == RasterWay::kCanvas || (way == RasterWay::kAuto && auto_one_pass)))
    result.grid = throughCanvas(pass, grid, plane.offset, canvasOf(reach), obstacles, counts);
  else
    result.grid = inTwoPasses(pass, grid, plane.offset, obstacles, counts);
  result.ground_inliers = counts.ground_inliers;
  result.finite_points = counts.finite;
  last_cells = static_cast<std::size_t>(result.grid.cols) * result.grid.rows;
  return result;
}

}  // namespace gppc::detail
