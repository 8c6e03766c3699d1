#include "gppc/detector.hpp"

#include <chrono>
#include <cstdint>
#include <vector>

#include "gppc/scan_surface.hpp"
#include "ground_estimate.hpp"
#include "rasterize_above_ground.hpp"
#include "scan_fill.hpp"

namespace gppc {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

TemplateBank loadBank(const DetectorConfig& config) {
  TemplateBank bank = config.match.template_bank.empty()
                          ? makeDefaultTemplateBank(config.grid.cell_size)
                          : loadTemplateBank(config.match.template_bank);
  if (std::abs(bank.cell_size - config.grid.cell_size) > 1e-6f)
    throw InvalidArgument("template bank cell size " + std::to_string(bank.cell_size) +
                          " m differs from grid.cell_size " +
                          std::to_string(config.grid.cell_size) + " m");
  return bank;
}

}  // namespace

Detector::Detector(DetectorConfig config)
    : config_((validate(config), std::move(config))), matcher_(loadBank(config_), config_.match, config_.compute) {}

DetectionResult Detector::detect(const CloudView& cloud) const {
  DetectionResult result;
  const auto start = Clock::now();

  auto t = Clock::now();
  // Without the count of the cloud's finite points where the plane does not need it: the
  // rasterization below counts them in its pass over every point.
  detail::GroundEstimate ground = detail::estimateGround(cloud, config_.ground, false);
  result.ground = std::move(ground.result);
  result.timing_ms.ground = msSince(t);
  if (!result.ground.found) {
    result.timing_ms.total = msSince(start);
    return result;
  }

  // Projection and grid map in one stage: rasterizeAboveGround builds buildGridMap's grid
  // from projectAboveGround's points without storing them.
  t = Clock::now();
  // With the scan's surface to fill, the rasterization marks which points are obstacles: the
  // fill's triangles have them as corners.
  thread_local std::vector<std::uint8_t> obstacles;
  if (config_.scan.fill_surface) obstacles.resize((cloud.points.size() + 7) / 8);
  detail::RasterizedGround raster = detail::rasterizeAboveGround(
      cloud, result.ground.plane, config_.ground, config_.projection, config_.grid, detail::RasterWay::kAuto,
      config_.compute.avx2, config_.scan.fill_surface ? obstacles.data() : nullptr);
  result.ground_inliers = raster.ground_inliers;
  if (!ground.finite_counted) result.ground.valid_points = raster.finite_points;
  result.frame = raster.frame;
  result.grid = std::move(raster.grid);
  result.timing_ms.project = msSince(t);

  t = Clock::now();
  if (config_.scan.fill_surface) {
    const ScanImage image = organizeScan(cloud);
    result.scan_rings = image.rings;
    result.grid = detail::fillScanSurface(std::move(result.grid), cloud, image, result.ground.plane,
                                          config_.ground, config_.projection, config_.scan,
                                          config_.grid.max_range, obstacles.data());
  }
  result.timing_ms.grid = msSince(t);

  t = Clock::now();
  result.matches = matcher_.match(result.grid);
  result.timing_ms.match = msSince(t);

  for (const BodyMatch& m : result.matches) {
    Casualty c;
    c.score = m.score;
    c.center = result.frame.toSensor(m.center);
    c.head = result.frame.toSensor(m.head);
    c.feet = result.frame.toSensor(m.feet);
    c.length = m.length;
    c.width = m.width;
    c.pose = matcher_.bank().templates.at(m.template_index).name;
    result.casualties.push_back(std::move(c));
  }
  result.timing_ms.total = msSince(start);
  return result;
}

DetectionResult detect(const CloudView& cloud, const DetectorConfig& config) {
  return Detector(config).detect(cloud);
}

}  // namespace gppc
