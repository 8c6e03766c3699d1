// Projection and grid in one stage for the detector: projectAboveGround followed by
// buildGridMap, without the projected points in between.
#pragma once

#include <cstdint>

#include "gppc/grid_map.hpp"
#include "gppc/projection.hpp"

namespace gppc::detail {

struct RasterizedGround {
  GroundFrame frame;
  GridMap grid;
  int ground_inliers = 0;  ///< points within the ground band, as ProjectionResult counts them
  int finite_points = 0;   ///< points with three finite coordinates (GroundResult::valid_points)
};

/// How rasterizeAboveGround() goes about it; every way gives the same grid.
enum class RasterWay {
  kAuto,       ///< by the thread's previous grid, or the cloud's layout (see Canvas in the .cpp)
  kCanvas,     ///< one pass into the thread's canvas of every cell in range, then a copy
  kTwoPasses,  ///< the extent first, then the cells
};

/// The grid buildGridMap(projectAboveGround(cloud, plane, ground, projection,
/// grid.max_range), grid) builds, cell for cell and bit for bit, from the cloud four points
/// at a time without storing the points: on a VGA frame the staged way writes and reads back
/// about 2 MB of points, with a branch and a capacity check per point. Either one pass into a
/// canvas of every lattice cell within max_range, kept by the thread (when it has at most four
/// million cells), whose cells are then copied out, or two passes, the first for the extent
/// (see the README's Speed: on the paper16 frame 33 M instructions for the two stages, 20 for
/// two passes, 15 for one).
/// grid.max_range as validate() bounds it (the lanes' cells are converted to int).
/// The points are read eight at a time with AVX2 where allow_avx2 and the CPU has it
/// (avx2Available() in cpu_features.hpp), four at a time otherwise: the same grid either way.
/// Unless null, `obstacles` ((n + 7) / 8 bytes for n points) receives which points are
/// obstacles, those projectAboveGround() keeps in `above`: bit i % 8 of byte i / 8 for point
/// i (the scan's surface fill takes its triangles' corners from them).
/// Throws InvalidArgument as buildGridMap does.
[[nodiscard]] RasterizedGround rasterizeAboveGround(const CloudView& cloud, const Plane& plane,
                                                    const GroundConfig& ground,
                                                    const ProjectionConfig& projection,
                                                    const GridConfig& grid,
                                                    RasterWay way = RasterWay::kAuto,
                                                    bool allow_avx2 = true,
                                                    std::uint8_t* obstacles = nullptr);

}  // namespace gppc::detail
