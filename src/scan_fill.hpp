// fillScanSurface() with the rasterization's obstacle bits (rasterize_above_ground.hpp), for
// the detector: the returns that are not obstacles are passed over without working out their
// heights again.
#pragma once

#include <cstdint>

#include "gppc/scan_surface.hpp"

namespace gppc::detail {

/// gppc::fillScanSurface(), the same grid bit for bit. Unless null, `obstacles` holds which
/// of the cloud's points projectAboveGround() keeps in `above` (as rasterizeAboveGround()
/// writes them): the only returns that can be corners of a filled triangle.
[[nodiscard]] GridMap fillScanSurface(GridMap grid, const CloudView& cloud, const ScanImage& image,
                                      const Plane& plane, const GroundConfig& ground,
                                      const ProjectionConfig& projection, const ScanConfig& scan,
                                      float max_range, const std::uint8_t* obstacles);

}  // namespace gppc::detail
