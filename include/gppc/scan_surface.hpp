// Stage 3b (not in the paper): the surface of a sparse scan between neighbouring returns.
//
// A camera's pixels lie a few millimetres apart on a lying body, so each return marking its
// own cell (Eq. (9)) outlines the body. A spinning LiDAR's rings do not: at 7 m the rings of a
// 64-beam sensor are half a metre apart on the floor, and a body is crossed by two or three
// arcs of returns with nothing between them. Neighbouring returns (the same beam at the next
// azimuth, the next beam at the same azimuth) that lie on one surface span a triangle of it;
// filling those triangles into the grid restores the body's footprint.
#pragma once

#include <cstdint>
#include <vector>

#include "gppc/config.hpp"
#include "gppc/grid_map.hpp"
#include "gppc/projection.hpp"
#include "gppc/types.hpp"

namespace gppc {

/// A scan as an image of rings (rows) by azimuth columns; each entry is an index into the
/// cloud's points, or -1 where the sensor returned nothing.
struct ScanImage {
  int rings = 0;
  int columns = 0;
  bool wraps = false;  ///< the last column neighbours the first (a full 360 deg spin)
  std::vector<std::int32_t> index;

  [[nodiscard]] std::int32_t at(int ring, int column) const {
    return index[static_cast<std::size_t>(ring) * columns + column];
  }
};

/// The image of a scan. An organized cloud is its own image (an Ouster-style driver's rows and
/// columns). An unorganized cloud from a spinning LiDAR, in the LiDAR's frame (z its spin
/// axis), is sorted into rings by its `rings` numbers when it has them (a driver's ring field),
/// else by elevation angle (every beam has a fixed elevation; lasers mounted off the axis, as
/// in some Velodynes, blur this at short range, so prefer the ring field), and into columns by
/// azimuth (the azimuth step is the median gap between returns of the fullest ring). Returns an
/// empty image (rings == 0) when the elevations do not fall into rings.
[[nodiscard]] ScanImage organizeScan(const CloudView& cloud);

/// Fills into the grid the triangles of neighbouring returns that are all kept obstacles
/// (heights in the projection's band) on one surface: edges along a ring no longer than
/// max_column_gap, across rings no longer than max_ring_gap, on the plane, and no edge longer
/// than 0.1 m rising more than max_step. Filled cells become occupied with the height
/// interpolated across the triangle (keeping a higher one already there), and are no longer
/// free. Cells outside the grid are skipped, and so are returns farther than max_range from the
/// sensor's foot (GridConfig::max_range, the projection's cut).
[[nodiscard]] GridMap fillScanSurface(GridMap grid, const CloudView& cloud, const ScanImage& image,
                                      const Plane& plane, const GroundConfig& ground,
                                      const ProjectionConfig& projection, const ScanConfig& scan,
                                      float max_range);

}  // namespace gppc
