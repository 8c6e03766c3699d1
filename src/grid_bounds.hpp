// The grid's cells and extent, shared by buildGridMap and the detector's one-pass
// rasterization (rasterize_above_ground.hpp), so that both put a point in the same cell.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "gppc/grid_map.hpp"

namespace gppc::detail {

/// The lattice cell of plane coordinate u: floor(u * (1 / cell)), on a lattice anchored at the
/// sensor's foot, so that a point's cell does not depend on what else is in the scene nor on
/// the grid's extent (which the detector learns only once every point is in). As a float: an
/// int cannot hold every float's; gridSpanning() checks the cells before they are converted.
inline float latticeCell(float u, float inv_cell) { return std::floor(u * inv_cell); }

/// The lattice cells of the points on the plane; empty while lo > hi.
struct CellBounds {
  float lo_c = std::numeric_limits<float>::max(), lo_r = std::numeric_limits<float>::max();
  float hi_c = std::numeric_limits<float>::lowest(), hi_r = std::numeric_limits<float>::lowest();

  void add(float c, float r) {
    lo_c = std::min(lo_c, c), hi_c = std::max(hi_c, c);
    lo_r = std::min(lo_r, r), hi_r = std::max(hi_r, r);
  }
  [[nodiscard]] bool empty() const { return lo_c > hi_c; }
  /// The lattice cell of the grid's cell (0, 0): one cell of padding.
  [[nodiscard]] int firstCol() const { return static_cast<int>(lo_c) - 1; }
  [[nodiscard]] int firstRow() const { return static_cast<int>(lo_r) - 1; }
};

/// 1 / cell_size, after checking it. Throws InvalidArgument for a cell size that is not
/// positive and finite.
[[nodiscard]] float inverseCellSize(const GridConfig& config);

/// The layout of the grid over `b` padded by one cell, its channels still empty vectors: its
/// cell (col, row) is the lattice cell (b.firstCol() + col, b.firstRow() + row), its corner
/// that cell's (no cells when `b` is empty). Throws InvalidArgument as buildGridMap documents,
/// and for cells more than 2^30 from the foot (which an int could not number).
[[nodiscard]] GridMap gridLayout(const CellBounds& b, const GridConfig& config, float sensor_height);

/// gridLayout() with every cell empty (not occupied, not free, height 0).
[[nodiscard]] GridMap gridSpanning(const CellBounds& b, const GridConfig& config, float sensor_height);

}  // namespace gppc::detail
