#include "json_io.hpp"

#include <cmath>
#include <stdexcept>

namespace gppc::io {

namespace {

using nlohmann::json;

json vec(const Eigen::Vector3f& v) { return json::array({v.x(), v.y(), v.z()}); }

Eigen::Vector3f toVec(const json& j, const char* name) {
  if (!j.contains(name) || !j[name].is_array() || j[name].size() != 3)
    throw std::runtime_error(std::string("missing or malformed '") + name + "'");
  return {j[name][0].get<float>(), j[name][1].get<float>(), j[name][2].get<float>()};
}

double round6(double v) { return std::round(v * 1e6) / 1e6; }

}  // namespace

json detectionJson(const std::string& input, const DetectionResult& r) {
  json out;
  out["input"] = input;
  json ground;
  ground["found"] = r.ground.found;
  if (r.ground.found) {
    ground["normal"] = vec(r.ground.plane.normal);
    ground["offset"] = r.ground.plane.offset;
    ground["inliers"] = r.ground_inliers;
  } else {
    ground["reason"] = r.ground.reason;
  }
  out["ground"] = ground;
  json dets = json::array();
  for (const Casualty& c : r.casualties)
    dets.push_back({{"score", c.score}, {"center", vec(c.center)}, {"head", vec(c.head)},
                    {"feet", vec(c.feet)}, {"length", c.length}, {"width", c.width},
                    {"pose", c.pose}});
  out["detections"] = dets;
  const auto& t = r.timing_ms;
  out["timing_ms"] = {{"ground", round6(t.ground)}, {"project", round6(t.project)},
                      {"grid", round6(t.grid)}, {"match", round6(t.match)},
                      {"total", round6(t.total)}};
  return out;
}

json truthJson(const sim::SceneTruth& t) {
  json people = json::array();
  for (const auto& p : t.people)
    people.push_back({{"center", vec(p.center)}, {"head", vec(p.head)}, {"feet", vec(p.feet)},
                      {"length", p.length}, {"width", p.width}, {"pose", p.pose},
                      {"stature", p.stature}, {"visible", p.visible}});
  return {{"protocol", t.protocol},
          {"index", t.index},
          {"sensor", t.sensor},
          {"frame", t.sensor == "xtion" ? "optical (x right, y down, z forward)"
                                        : "lidar (x forward, y left, z up)"},
          {"floor", {{"normal", vec(t.floor.normal)}, {"offset", t.floor.offset}}},
          {"mount", {{"height", t.height}, {"pitch_deg", t.pitch_deg}, {"roll_deg", t.roll_deg}}},
          {"people", people},
          {"clutter", t.clutter}};
}

sim::SceneTruth truthFromJson(const json& j) {
  sim::SceneTruth t;
  try {
    t.protocol = j.at("protocol").get<std::string>();
    t.index = j.at("index").get<int>();
    t.sensor = j.at("sensor").get<std::string>();
    t.floor.normal = toVec(j.at("floor"), "normal");
    t.floor.offset = j.at("floor").at("offset").get<float>();
    t.height = j.at("mount").at("height").get<float>();
    t.pitch_deg = j.at("mount").at("pitch_deg").get<float>();
    t.roll_deg = j.at("mount").at("roll_deg").get<float>();
    for (const auto& p : j.at("people")) {
      sim::PersonTruth q;
      q.center = toVec(p, "center");
      q.head = toVec(p, "head");
      q.feet = toVec(p, "feet");
      q.length = p.at("length").get<float>();
      q.width = p.at("width").get<float>();
      q.pose = p.at("pose").get<std::string>();
      q.stature = p.value("stature", 0.0f);
      q.visible = p.value("visible", 1.0f);
      t.people.push_back(q);
    }
    if (j.contains("clutter")) t.clutter = j["clutter"].get<std::vector<std::string>>();
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("malformed ground truth: ") + e.what());
  }
  return t;
}

std::vector<eval::DetectionRecord> detectionsFromJson(const json& line) {
  std::vector<eval::DetectionRecord> out;
  if (!line.contains("detections")) return out;
  for (const auto& d : line["detections"])
    out.push_back({d.at("score").get<float>(), toVec(d, "center"), toVec(d, "head"), toVec(d, "feet")});
  return out;
}

json reportJson(const eval::Report& report) {
  const auto metrics = [](const eval::Metrics& m) {
    return json{{"scenes", m.scenes}, {"positives", m.positives}, {"ignored", m.ignored},
                {"tp", m.tp}, {"fp", m.fp}, {"fn", m.fn}, {"precision", m.precision},
                {"recall", m.recall}, {"f1", m.f1}, {"average_precision", m.average_precision},
                {"center_error_median_m", m.center_error_median},
                {"center_error_p90_m", m.center_error_p90},
                {"axis_error_median_deg", m.axis_error_median},
                {"head_accuracy", m.head_accuracy}, {"fp_per_scene", m.fp_per_scene}};
  };
  json out;
  out["overall"] = metrics(report.overall);
  for (const auto& [name, group] :
       {std::pair{"by_pose", &report.by_pose}, {"by_sensor", &report.by_sensor},
        {"by_pitch", &report.by_pitch}, {"by_visibility", &report.by_visibility},
        {"by_range", &report.by_range}}) {
    json g = json::object();
    for (const auto& [k, m] : *group) g[k] = metrics(m);
    out[name] = g;
  }
  json failures = json::array();
  for (const auto& f : report.failures)
    failures.push_back({{"id", f.id}, {"kind", f.kind}, {"score", f.score}, {"what", f.what},
                        {"where", vec(f.where)}});
  out["failures"] = failures;
  return out;
}

}  // namespace gppc::io
