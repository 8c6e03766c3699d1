// The interface of rasterizeAboveGround()'s per-point pass (raster_kernel.hpp) between the
// baseline file and the AVX2 one: plain numbers and pointers, nothing whose code either file
// would compile for itself.
#pragma once

#include <cstddef>
#include <cstdint>

namespace gppc::detail {

/// The pass's constants: the plane n.x + d, the frame's origin and axes, the ground band
/// t + g r^2, the kept heights, the squared range and 1 / cell.
struct RasterScalars {
  float nx, ny, nz, d;
  float ox, oy, oz;
  float ux, uy, uz;
  float vx, vy, vz;
  float threshold, growth;
  float min_h, max_h, max_range2, inv_cell;
};

/// Where the pass marks cells: arrays of `width` cells a row whose cell (0, 0) is the lattice
/// cell (col0, row0); and, unless null, which points mark a cell occupied (the obstacles):
/// bit i % 8 of obstacles[i / 8] for point i, (n + 7) / 8 bytes.
struct RasterTarget {
  std::uint8_t* occupied;
  std::uint8_t* seen;
  float* max_height;
  int col0, row0, width;
  std::uint8_t* obstacles;
};

/// What the pass found: the bounds of the kept points' u / cell and v / cell (before the
/// floor; empty while lo > hi), the points within the ground band, and the points with three
/// finite coordinates. An aggregate without default values, whose constructor neither file
/// compiles.
struct RasterPassResult {
  float lo_c, lo_r, hi_c, hi_r;
  int ground_inliers, finite;
};

/// The pass eight points at a time with AVX2 (rasterize_avx2.cpp), with the bounds and with
/// the marks as asked. Only where avx2Available() (cpu_features.hpp).
void rasterPassAvx2(const float* xyz, std::size_t n, const RasterScalars& s, const RasterTarget& to,
                    bool bounds, bool mark, RasterPassResult& out);

}  // namespace gppc::detail
