#include "detect_bridge.hpp"

#include <stdexcept>

#include "config_yaml.hpp"
#include "gppc/detector.hpp"
#include "json_io.hpp"

namespace gppc::bridge {

namespace {

Vec3 toVec(const Point3f& p) { return {p.x(), p.y(), p.z()}; }

}  // namespace

struct Detector::Impl {
  gppc::Detector detector;
};

Detector::Detector(const std::string& config_path)
    : impl_(std::make_unique<Impl>(Impl{gppc::Detector(io::configFrom(config_path))})) {}

Detector::~Detector() = default;

Result Detector::detect(const Points& cloud, const std::string& input_name) const {
  if (!cloud.rings.empty() && cloud.rings.size() != cloud.points.size())
    throw std::invalid_argument("bridge::Points: one ring per point, or none");
  CloudView view;
  view.points = cloud.points;
  view.width = cloud.height > 1 ? cloud.width : 0;
  view.height = cloud.height > 1 ? cloud.height : 0;
  view.rings = cloud.rings;
  const DetectionResult r = impl_->detector.detect(view);
  Result out;
  out.ground_found = r.ground.found;
  out.ground_reason = r.ground.reason;
  out.ground_normal = toVec(r.ground.plane.normal);
  out.ground_offset = r.ground.plane.offset;
  for (const gppc::Casualty& c : r.casualties)
    out.casualties.push_back({c.score, toVec(c.center), toVec(c.head), toVec(c.feet), c.length, c.width, c.pose});
  out.json = io::detectionJson(input_name, r).dump();
  return out;
}

}  // namespace gppc::bridge
