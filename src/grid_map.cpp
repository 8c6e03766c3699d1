#include "gppc/grid_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include <fmt/format.h>

#include "grid_bounds.hpp"

namespace gppc {

int GridMap::occupiedCount() const {
  return static_cast<int>(std::count(occupied.begin(), occupied.end(), std::uint8_t{1}));
}

namespace detail {

float inverseCellSize(const GridConfig& config) {
  if (!(config.cell_size > 0.0f) || !std::isfinite(config.cell_size))
    throw InvalidArgument(fmt::format("grid.cell_size must be positive, got {}", config.cell_size));
  return 1.0f / config.cell_size;
}

GridMap gridLayout(const CellBounds& b, const GridConfig& config, float sensor_height) {
  (void)inverseCellSize(config);
  GridMap grid;
  grid.cell_size = config.cell_size;
  grid.sensor_height = std::max(0.0f, sensor_height);
  if (b.empty()) return grid;  // nothing on or above the floor: an empty grid

  constexpr float kFarthest = static_cast<float>(1 << 30);
  if (!(std::max(std::abs(b.lo_c), std::abs(b.hi_c)) < kFarthest &&
        std::max(std::abs(b.lo_r), std::abs(b.hi_r)) < kFarthest))
    throw InvalidArgument(fmt::format(
        "points lie {:.3g} m from the sensor's foot: too far for a grid",
        std::max({std::abs(b.lo_c), std::abs(b.hi_c), std::abs(b.lo_r), std::abs(b.hi_r)}) *
            config.cell_size));
  const double cols = static_cast<double>(b.hi_c) - b.lo_c + 3.0;
  const double rows = static_cast<double>(b.hi_r) - b.lo_r + 3.0;
  if (cols * rows > double(1 << 26))
    throw InvalidArgument(
        fmt::format("grid of {:.0f} x {:.0f} cells is too large (cell_size {} m, max_range {} m)",
                    cols, rows, config.cell_size, config.max_range));
  grid.cols = static_cast<int>(cols);
  grid.rows = static_cast<int>(rows);
  // The corner of lattice cell k is k * cell (one rounding, as latticeCell's product).
  grid.origin_u = static_cast<float>(b.firstCol()) * config.cell_size;
  grid.origin_v = static_cast<float>(b.firstRow()) * config.cell_size;
  return grid;
}

GridMap gridSpanning(const CellBounds& b, const GridConfig& config, float sensor_height) {
  GridMap grid = gridLayout(b, config, sensor_height);
  const std::size_t cells = static_cast<std::size_t>(grid.cols) * grid.rows;
  grid.occupied.assign(cells, 0);
  grid.free.assign(cells, 0);
  grid.max_height.assign(cells, 0.0f);
  return grid;
}

}  // namespace detail

GridMap buildGridMap(const ProjectionResult& projection, const GridConfig& config) {
  const float inv = detail::inverseCellSize(config);
  // A point's lattice cell (see detail::latticeCell); points with a coordinate that is not
  // finite have none and are left out.
  const auto cellOf = [inv](float u, float v) {
    return std::pair{detail::latticeCell(u, inv), detail::latticeCell(v, inv)};
  };
  const auto finite = [](const std::pair<float, float>& c) {
    return std::isfinite(c.first) && std::isfinite(c.second);
  };
  detail::CellBounds b;
  for (const auto& p : projection.above)
    if (const auto c = cellOf(p.u, p.v); finite(c)) b.add(c.first, c.second);
  for (const auto& q : projection.floor)
    if (const auto c = cellOf(q.x(), q.y()); finite(c)) b.add(c.first, c.second);
  GridMap grid = detail::gridSpanning(b, config, projection.frame.plane.offset);
  if (grid.occupied.empty()) return grid;

  // Within the bounds just checked: every cell converts, and lies inside the padding.
  const int col0 = b.firstCol(), row0 = b.firstRow();
  const auto indexOf = [&](const std::pair<float, float>& c) {
    return grid.index(static_cast<int>(c.first) - col0, static_cast<int>(c.second) - row0);
  };
  for (const auto& p : projection.above) {
    const auto c = cellOf(p.u, p.v);
    if (!finite(c)) continue;
    const std::size_t i = indexOf(c);
    grid.occupied[i] = 1;
    grid.max_height[i] = std::max(grid.max_height[i], p.h);
  }
  // Free: floor seen and no obstacle (the obstacles are in by now). Not a pass over every cell
  // after the points: a LiDAR's grid has over a million cells and a few thousand floor points.
  for (const auto& q : projection.floor) {
    const auto c = cellOf(q.x(), q.y());
    if (!finite(c)) continue;
    const std::size_t i = indexOf(c);
    grid.free[i] = !grid.occupied[i];
  }
  return grid;
}

}  // namespace gppc
