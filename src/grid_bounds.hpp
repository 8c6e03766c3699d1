// The grid's extent from the points it holds, shared by buildGridMap and the detector's
// one-pass rasterization (rasterize_above_ground.hpp), so both lay out the same cells.
#pragma once

#include <algorithm>
#include <limits>

#include "gppc/grid_map.hpp"

namespace gppc::detail {

/// The bounding box of the points on the plane, in (u, v) [m]; empty while lo > hi.
struct GridBounds {
  float lo_u = std::numeric_limits<float>::max(), lo_v = std::numeric_limits<float>::max();
  float hi_u = std::numeric_limits<float>::lowest(), hi_v = std::numeric_limits<float>::lowest();

  void add(float u, float v) {
    lo_u = std::min(lo_u, u), hi_u = std::max(hi_u, u);
    lo_v = std::min(lo_v, v), hi_v = std::max(hi_v, v);
  }
};

/// An all-empty grid over `b` padded by one cell, its corner snapped to a multiple of the cell
/// (no cells when `b` is empty). Throws InvalidArgument as buildGridMap documents.
[[nodiscard]] GridMap gridSpanning(const GridBounds& b, const GridConfig& config, float sensor_height);

}  // namespace gppc::detail
