// Projection and grid in one stage for the detector: projectAboveGround followed by
// buildGridMap, without the projected points in between.
#pragma once

#include "gppc/grid_map.hpp"
#include "gppc/projection.hpp"

namespace gppc::detail {

struct RasterizedGround {
  GroundFrame frame;
  GridMap grid;
  int ground_inliers = 0;  ///< points within the ground band, as ProjectionResult counts them
};

/// The grid buildGridMap(projectAboveGround(cloud, plane, ground, projection,
/// grid.max_range), grid) builds, cell for cell and bit for bit, from two passes over the cloud
/// four points at a time: the first finds the extent of the floor and obstacle points, the
/// second marks their cells. Nothing is stored per point: on a VGA frame the staged way
/// writes and reads back about 2 MB of points, with a branch and a capacity check per point
/// (on the paper16 frame 33 against 20 M instructions, 2.8 against 1.8-2.0 ms at best; see
/// the README's Speed).
/// Throws InvalidArgument as buildGridMap does.
[[nodiscard]] RasterizedGround rasterizeAboveGround(const CloudView& cloud, const Plane& plane,
                                                    const GroundConfig& ground,
                                                    const ProjectionConfig& projection,
                                                    const GridConfig& grid);

}  // namespace gppc::detail
