// The evaluator on hand-computed cases.
#include <gtest/gtest.h>

#include "gppc/eval/evaluate.hpp"

using namespace gppc;
using namespace gppc::eval;

namespace {

sim::PersonTruth person(float x, float y, float visible = 1.0f) {
  sim::PersonTruth p;
  p.center = {x, y, 0};
  p.head = {x + 0.8f, y, 0};
  p.feet = {x - 0.8f, y, 0};
  p.pose = "supine";
  p.visible = visible;
  return p;
}

DetectionRecord det(float score, float x, float y, float dir = 1.0f) {
  return {score, {x, y, 0}, {x + dir * 0.8f, y + 0.1f, 0}, {x - dir * 0.8f, y - 0.1f, 0}};
}

}  // namespace

TEST(Evaluate, HandComputedCase) {
  // Scene a: two people; one found (0.1 m off), one missed; one false alarm far away.
  // Scene b: one person found twice (the weaker is a false alarm), head end reversed.
  // Scene c: nobody, nothing found.
  SceneRecord a, b, c;
  a.id = "a", b.id = "b", c.id = "c";
  a.truth.sensor = b.truth.sensor = c.truth.sensor = "xtion";
  a.truth.people = {person(0, 0), person(3, 0)};
  a.detections = {det(0.9f, 0.1f, 0), det(0.6f, 0, 5)};
  b.truth.people = {person(1, 1)};
  b.detections = {det(0.8f, 1, 1, -1.0f), det(0.7f, 1.2f, 1)};
  const Report r = evaluate({a, b, c}, EvalConfig{});
  const Metrics& m = r.overall;
  EXPECT_EQ(m.scenes, 3);
  EXPECT_EQ(m.positives, 3);
  EXPECT_EQ(m.tp, 2);
  EXPECT_EQ(m.fp, 2);
  EXPECT_EQ(m.fn, 1);
  EXPECT_DOUBLE_EQ(m.precision, 0.5);
  EXPECT_DOUBLE_EQ(m.recall, 2.0 / 3.0);
  EXPECT_NEAR(m.fp_per_scene, 2.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.head_accuracy, 0.5);
  EXPECT_NEAR(m.center_error_median, 0.05, 1e-6);  // errors 0.1 and 0.0
  // Axis error: atan(0.1 / 0.8) = 7.125 deg for both.
  EXPECT_NEAR(m.axis_error_median, 7.125, 0.01);
  // AP: ranked 0.9 TP, 0.8 TP, 0.7 FP, 0.6 FP -> precision 1 up to recall 2/3.
  EXPECT_NEAR(m.average_precision, 2.0 / 3.0, 1e-9);
  EXPECT_EQ(r.failures.size(), 3u);
  EXPECT_EQ(r.failures.front().kind, "false_alarm");
}

TEST(Evaluate, BarelyVisiblePeopleAreDontCare) {
  SceneRecord s;
  s.truth.people = {person(0, 0, 0.2f), person(3, 3, 0.3f)};
  s.detections = {det(0.9f, 0, 0)};
  const Report r = evaluate({s}, EvalConfig{});
  EXPECT_EQ(r.overall.positives, 0);
  EXPECT_EQ(r.overall.ignored, 2);
  EXPECT_EQ(r.overall.fp, 0);  // found a don't-care person: no false alarm
  EXPECT_EQ(r.overall.fn, 0);
}

TEST(Evaluate, MatchDistanceIsConfigurable) {
  SceneRecord s;
  s.truth.people = {person(0, 0)};
  s.detections = {det(0.9f, 0.5f, 0)};
  EXPECT_EQ(evaluate({s}, EvalConfig{}).overall.tp, 0);
  EvalConfig loose;
  loose.match_distance = 0.6f;
  EXPECT_EQ(evaluate({s}, loose).overall.tp, 1);
}
