// Stage 3: the grid map on the ground plane (paper, Sec. IV-C, Eq. (9)).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "gppc/config.hpp"
#include "gppc/projection.hpp"

namespace gppc {

/// A raster on the ground plane, in the GroundFrame's (u, v) axes. Cell (col, row) covers
/// u in [origin_u + col*cell, origin_u + (col+1)*cell) and likewise v with row: column index
/// grows with u, row index with v. Channels are stored row by row. The cells lie on one
/// lattice anchored at the sensor's foot: a point at u is in the column floor(u * (1 / cell))
/// less the corner's, origin_u / cell (a whole number), whatever else is in the scene.
struct GridMap {
  int cols = 0;
  int rows = 0;
  float cell_size = 0.02f;  ///< [m]
  float origin_u = 0.0f;    ///< u of the grid's corner [m]
  float origin_v = 0.0f;    ///< v of the grid's corner [m]
  /// Height of the sensor above the plane [m]; its foot is at (u, v) = (0, 0). 0 when unknown.
  float sensor_height = 0.0f;
  /// Eq. (9): c(i) = 1 when at least one projected point lies in the cell, else 0.
  std::vector<std::uint8_t> occupied;
  /// 1 where floor points were seen and no obstacle: known free. Cells neither occupied nor
  /// free are unknown (out of view, or hidden behind something).
  std::vector<std::uint8_t> free;
  std::vector<float> max_height;  ///< highest projected point in the cell [m]; 0 when empty

  [[nodiscard]] std::size_t index(int col, int row) const {
    return static_cast<std::size_t>(row) * cols + col;
  }
  [[nodiscard]] bool contains(int col, int row) const {
    return col >= 0 && row >= 0 && col < cols && row < rows;
  }
  /// Plane coordinates of a cell's centre [m].
  [[nodiscard]] Eigen::Vector2f cellCenter(float col, float row) const {
    return {origin_u + (col + 0.5f) * cell_size, origin_v + (row + 0.5f) * cell_size};
  }
  /// Fractional cell coordinates (col, row) of plane point (u, v): cell centres are integers.
  [[nodiscard]] Eigen::Vector2f toCell(const Eigen::Vector2f& uv) const {
    return {(uv.x() - origin_u) / cell_size - 0.5f, (uv.y() - origin_v) / cell_size - 0.5f};
  }
  [[nodiscard]] int occupiedCount() const;
};

/// Rasterizes the projection: the grid spans the occupied and free points (padded by one
/// cell), cells take the occupancy of Eq. (9), the free flag and the maximum height. Points
/// with a coordinate that is not finite are left out.
/// Throws InvalidArgument for a cell size that is not positive, a grid over 2^26 cells, or
/// points more than 2^30 cells from the sensor's foot.
[[nodiscard]] GridMap buildGridMap(const ProjectionResult& projection, const GridConfig& config);

}  // namespace gppc
