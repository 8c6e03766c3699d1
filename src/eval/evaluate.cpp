#include "gppc/eval/evaluate.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

namespace gppc::eval {

namespace {

struct Accumulator {
  Metrics m;
  std::vector<double> center_errors, axis_errors;
  int head_right = 0;
  std::vector<std::pair<float, bool>> scored;  // (score, true positive) of counted detections
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

Metrics finish(Accumulator& a) {
  Metrics& m = a.m;
  m.precision = m.tp + m.fp ? double(m.tp) / (m.tp + m.fp) : 1.0;
  m.recall = m.positives ? double(m.tp) / m.positives : 1.0;
  m.f1 = m.precision + m.recall > 0 ? 2 * m.precision * m.recall / (m.precision + m.recall) : 0;
  m.center_error_median = quantile(a.center_errors, 0.5);
  m.center_error_p90 = quantile(a.center_errors, 0.9);
  m.axis_error_median = quantile(a.axis_errors, 0.5);
  m.head_accuracy = m.tp ? double(a.head_right) / m.tp : 0.0;
  m.fp_per_scene = m.scenes ? double(m.fp) / m.scenes : 0.0;
  // Average precision: area under the precision-recall curve, precision made monotone.
  std::sort(a.scored.begin(), a.scored.end(), [](auto& x, auto& y) { return x.first > y.first; });
  std::vector<double> prec, rec;
  int tp = 0, fp = 0;
  for (const auto& [score, ok] : a.scored) {
    (ok ? tp : fp)++;
    prec.push_back(double(tp) / (tp + fp));
    rec.push_back(m.positives ? double(tp) / m.positives : 0.0);
  }
  for (int i = static_cast<int>(prec.size()) - 2; i >= 0; --i) prec[i] = std::max(prec[i], prec[i + 1]);
  double ap = 0, last_recall = 0;
  for (std::size_t i = 0; i < prec.size(); ++i) {
    ap += (rec[i] - last_recall) * prec[i];
    last_recall = rec[i];
  }
  m.average_precision = m.positives ? ap : (m.fp == 0 ? 1.0 : 0.0);
  return m;
}

std::string pitchBucket(float pitch) {
  const int lo = static_cast<int>(std::floor(pitch / 10.0f)) * 10;
  return fmt::format("{:02d}-{:02d}deg", lo, lo + 10);
}

/// Distance of a person's centre from the sensor [m], in buckets.
std::string rangeBucket(const Point3f& centre) {
  const float r = centre.norm();
  if (r < 4.0f) return "0-4m";
  if (r < 7.0f) return "4-7m";
  return "7m+";
}

std::string visibilityBucket(float v) {
  if (v < 0.5f) return "<50%";
  if (v < 0.8f) return "50-80%";
  return ">=80%";
}

}  // namespace

Report evaluate(const std::vector<SceneRecord>& scenes, const EvalConfig& config) {
  Accumulator overall;
  std::map<std::string, Accumulator> pose, sensor, pitch, visibility, range;
  Report report;
  for (const SceneRecord& s : scenes) {
    const auto& people = s.truth.people;
    const std::array<Accumulator*, 3> scene_groups = {&overall, &sensor[s.truth.sensor],
                                                      &pitch[pitchBucket(s.truth.pitch_deg)]};
    for (auto* g : scene_groups) ++g->m.scenes;
    // The groups a person counts in: the scene's, and those of the person's pose, visibility
    // and range.
    const auto personGroups = [&](const sim::PersonTruth& gt) {
      return std::array<Accumulator*, 6>{scene_groups[0], scene_groups[1], scene_groups[2],
                                         &pose[gt.pose], &visibility[visibilityBucket(gt.visible)],
                                         &range[rangeBucket(gt.center)]};
    };
    std::vector<std::size_t> order(s.detections.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return s.detections[a].score > s.detections[b].score;
    });
    std::vector<int> taken(people.size(), 0);
    for (const std::size_t di : order) {
      const DetectionRecord& d = s.detections[di];
      int best = -1;
      float best_dist = config.match_distance;
      for (std::size_t k = 0; k < people.size(); ++k) {
        const float dist = (people[k].center - d.center).norm();
        if (!taken[k] && dist <= best_dist) best = static_cast<int>(k), best_dist = dist;
      }
      if (best < 0) {
        for (auto* g : scene_groups) ++g->m.fp, g->scored.push_back({d.score, false});
        report.failures.push_back({s.id, "false_alarm", d.score, "detection", d.center});
        continue;
      }
      taken[best] = 1;
      const auto& gt = people[best];
      if (gt.visible < config.min_visible) continue;  // don't care
      const Eigen::Vector3f da = (d.head - d.feet).normalized(), ga = (gt.head - gt.feet).normalized();
      const double axis = std::acos(std::clamp(std::abs(double(da.dot(ga))), 0.0, 1.0)) * 180.0 / M_PI;
      for (auto* g : personGroups(gt)) {
        ++g->m.tp;
        g->scored.push_back({d.score, true});
        g->center_errors.push_back(best_dist);
        g->axis_errors.push_back(axis);
        g->head_right += da.dot(ga) > 0.0f;
      }
    }
    for (std::size_t k = 0; k < people.size(); ++k) {
      const auto& gt = people[k];
      const auto groups = personGroups(gt);
      if (gt.visible < config.min_visible) {
        for (auto* g : groups) ++g->m.ignored;
        continue;
      }
      for (auto* g : groups) ++g->m.positives;
      if (!taken[k]) {
        for (auto* g : groups) ++g->m.fn;
        report.failures.push_back({s.id, "miss", gt.visible, gt.pose, gt.center});
      }
    }
  }
  report.overall = finish(overall);
  for (auto& [k, a] : pose) report.by_pose[k] = finish(a);
  for (auto& [k, a] : sensor) report.by_sensor[k] = finish(a);
  for (auto& [k, a] : pitch) report.by_pitch[k] = finish(a);
  for (auto& [k, a] : visibility) report.by_visibility[k] = finish(a);
  for (auto& [k, a] : range) report.by_range[k] = finish(a);
  std::stable_sort(report.failures.begin(), report.failures.end(), [](const Failure& a, const Failure& b) {
    if (a.kind != b.kind) return a.kind == "false_alarm";
    return a.kind == "false_alarm" ? a.score > b.score : a.score > b.score;
  });
  return report;
}

}  // namespace gppc::eval
