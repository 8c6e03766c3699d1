#include "gppc/grid_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <fmt/format.h>

#include "grid_bounds.hpp"

namespace gppc {

int GridMap::occupiedCount() const {
  return static_cast<int>(std::count(occupied.begin(), occupied.end(), std::uint8_t{1}));
}

namespace detail {

GridMap gridSpanning(const GridBounds& b, const GridConfig& config, float sensor_height) {
  if (!(config.cell_size > 0.0f) || !std::isfinite(config.cell_size))
    throw InvalidArgument(fmt::format("grid.cell_size must be positive, got {}", config.cell_size));
  GridMap grid;
  grid.cell_size = config.cell_size;
  grid.sensor_height = std::max(0.0f, sensor_height);
  if (b.lo_u > b.hi_u) return grid;  // nothing on or above the floor: an empty grid

  const float cell = config.cell_size;
  // Snap the corner to a multiple of the cell so that the same point always falls in a cell
  // with the same bounds, whatever else is in the scene.
  grid.origin_u = (std::floor(b.lo_u / cell) - 1.0f) * cell;
  grid.origin_v = (std::floor(b.lo_v / cell) - 1.0f) * cell;
  const double cols = std::floor((b.hi_u - grid.origin_u) / cell) + 2.0;
  const double rows = std::floor((b.hi_v - grid.origin_v) / cell) + 2.0;
  if (cols * rows > double(1 << 26))
    throw InvalidArgument(fmt::format(
        "grid of {:.0f} x {:.0f} cells is too large (cell_size {} m, max_range {} m)", cols, rows,
        cell, config.max_range));
  grid.cols = static_cast<int>(cols);
  grid.rows = static_cast<int>(rows);
  const std::size_t cells = static_cast<std::size_t>(grid.cols) * grid.rows;
  grid.occupied.assign(cells, 0);
  grid.free.assign(cells, 0);
  grid.max_height.assign(cells, 0.0f);
  return grid;
}

}  // namespace detail

GridMap buildGridMap(const ProjectionResult& projection, const GridConfig& config) {
  detail::GridBounds b;
  for (const auto& p : projection.above) b.add(p.u, p.v);
  for (const auto& q : projection.floor) b.add(q.x(), q.y());
  GridMap grid = detail::gridSpanning(b, config, projection.frame.plane.offset);
  if (grid.occupied.empty()) return grid;

  const float inv = 1.0f / grid.cell_size;
  const auto cellOf = [&](float u, float v) {
    const int col = static_cast<int>((u - grid.origin_u) * inv);
    const int row = static_cast<int>((v - grid.origin_v) * inv);
    return grid.index(std::clamp(col, 0, grid.cols - 1), std::clamp(row, 0, grid.rows - 1));
  };
  for (const auto& p : projection.above) {
    const std::size_t i = cellOf(p.u, p.v);
    grid.occupied[i] = 1;
    grid.max_height[i] = std::max(grid.max_height[i], p.h);
  }
  // Free: floor seen and no obstacle (the obstacles are in by now). Not a pass over every cell
  // after the points: a LiDAR's grid has over a million cells and a few thousand floor points.
  for (const auto& q : projection.floor) {
    const std::size_t i = cellOf(q.x(), q.y());
    grid.free[i] = !grid.occupied[i];
  }
  return grid;
}

}  // namespace gppc
