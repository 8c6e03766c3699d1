// Matching finds a synthetic body footprint at a known position and heading, all round the
// circle, with the head end right; and stays quiet on shapes that are not bodies.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "gppc/body_matcher.hpp"
#include "credit_bound.hpp"

using namespace gppc;

namespace {

/// A grid of seen-free floor with a body's footprint (and heights) stamped in, its centroid at
/// plane point `centre` and its feet->head axis at `heading`.
GridMap gridWithBody(const BodyShape& shape, const BodyPose& pose, Eigen::Vector2f centre,
                     float heading, BodyTemplate* out = nullptr) {
  const float cell = 0.02f;
  const PosedBody body = poseBody(shape, pose);
  const BodyTemplate t = makeTemplate(body, cell, pose.name);
  if (out) *out = t;
  GridMap g;
  g.cell_size = cell;
  g.cols = g.rows = 200;  // 4 m x 4 m
  g.origin_u = g.origin_v = 0.0f;
  g.occupied.assign(200 * 200, 0);
  g.free.assign(200 * 200, 1);
  g.max_height.assign(200 * 200, 0.0f);
  // Rotate so that the template's feet->head axis points along `heading`.
  const Eigen::Vector2f axis = t.head - t.feet;
  const float rot = heading - std::atan2(axis.y(), axis.x());
  const Eigen::Matrix2f R = Eigen::Rotation2Df(-rot).toRotationMatrix();
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const Eigen::Vector2f q = R * (g.cellCenter(c, r) - centre) / cell;
      const int tc = static_cast<int>(std::lround(q.x())) + t.cols / 2;
      const int tr = static_cast<int>(std::lround(q.y())) + t.rows / 2;
      if (tc < 0 || tr < 0 || tc >= t.cols || tr >= t.rows) continue;
      const float h = t.height[static_cast<std::size_t>(tr) * t.cols + tc];
      if (h > 0) g.occupied[g.index(c, r)] = 1, g.free[g.index(c, r)] = 0, g.max_height[g.index(c, r)] = h;
    }
  return g;
}

/// g with the occupied cells of `other` (a grid of the same layout) stamped in.
void addOccupied(GridMap& g, const GridMap& other) {
  for (std::size_t i = 0; i < g.occupied.size(); ++i)
    if (other.occupied[i]) g.occupied[i] = 1, g.free[i] = 0, g.max_height[i] = other.max_height[i];
}

/// g with a box `height` m high over the plane rectangle (lo, hi) [m], a bench or a table.
void addBox(GridMap& g, Eigen::Vector2f lo, Eigen::Vector2f hi, float height) {
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const Eigen::Vector2f p = g.cellCenter(static_cast<float>(c), static_cast<float>(r));
      if (p.x() > lo.x() && p.x() < hi.x() && p.y() > lo.y() && p.y() < hi.y()) {
        const std::size_t i = g.index(c, r);
        g.occupied[i] = 1, g.free[i] = 0, g.max_height[i] = height;
      }
    }
}

float angleDiffDeg(float a, float b) {
  float d = std::fmod(std::abs(a - b), 2.0f * float(M_PI));
  if (d > float(M_PI)) d = 2.0f * float(M_PI) - d;
  return d * 180.0f / float(M_PI);
}

class MatcherHeadings : public ::testing::TestWithParam<int> {};

}  // namespace

TEST_P(MatcherHeadings, FindsBodyAtKnownPoseWithHeadRight) {
  static const BodyMatcher matcher(makeDefaultTemplateBank(0.02f), MatchConfig{});
  const float heading = static_cast<float>(GetParam()) * float(M_PI) / 180.0f;
  const Eigen::Vector2f centre(2.03f, 1.97f);
  // Statures between the bank's (1.62, 1.85 m) are covered by FindsEveryStandardPose.
  const float stature = GetParam() % 2 ? 1.62f : 1.85f;
  const GridMap g = gridWithBody({stature, 1.0f}, standardPoses()[0], centre, heading);
  const auto found = matcher.match(g);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_LT((found[0].center - centre).norm(), 2 * 0.02f);
  EXPECT_LT(angleDiffDeg(found[0].heading, heading), 5.0f);
  // Head end right: the head point lies on the heading side of the centre.
  EXPECT_GT((found[0].head - found[0].center).dot(Eigen::Vector2f(std::cos(heading), std::sin(heading))), 0.5f);
  EXPECT_GT(found[0].score, 0.75f);
}

INSTANTIATE_TEST_SUITE_P(AllRound, MatcherHeadings, ::testing::Range(0, 360, 17));

TEST(BodyMatcher, FindsEveryStandardPose) {
  const BodyMatcher matcher(makeDefaultTemplateBank(0.02f), MatchConfig{});
  for (const BodyPose& pose : standardPoses()) {
    const GridMap g = gridWithBody({1.7f, 1.05f}, pose, {2.0f, 2.0f}, 0.7f);
    const auto found = matcher.match(g);
    ASSERT_EQ(found.size(), 1u) << pose.name;
    EXPECT_LT((found[0].center - Eigen::Vector2f(2.0f, 2.0f)).norm(), 0.1f) << pose.name;
  }
}

TEST(BodyMatcher, QuietOnAFlatBoxAndALine) {
  const BodyMatcher matcher(makeDefaultTemplateBank(0.02f), MatchConfig{});
  GridMap g = gridWithBody({1.75f, 1.0f}, standardPoses()[0], {-10.0f, -10.0f}, 0.0f);  // off-grid
  ASSERT_EQ(g.occupiedCount(), 0);
  // A 1.8 x 0.5 m box 0.3 m high, and a 3 m wall base line 4 cm thick.
  for (int r = 20; r < 45; ++r)
    for (int c = 20; c < 110; ++c) g.occupied[g.index(c, r)] = 1, g.free[g.index(c, r)] = 0, g.max_height[g.index(c, r)] = 0.3f;
  for (int r = 150; r < 152; ++r)
    for (int c = 20; c < 170; ++c) g.occupied[g.index(c, r)] = 1, g.free[g.index(c, r)] = 0, g.max_height[g.index(c, r)] = 0.5f;
  EXPECT_TRUE(matcher.match(g).empty());
}

TEST(BodyMatcher, ABodyOutlineAtOneHeightIsNoBody) {
  // The relief factor: a thing with a body's outline but the same top all along (a box, a
  // cushion cut to shape) keeps the shape evidence and loses the relief.
  MatchConfig low;
  low.score_threshold = 0.05f;
  const BodyMatcher matcher(makeDefaultTemplateBank(0.02f), low);
  const GridMap body = gridWithBody({1.75f, 1.0f}, standardPoses()[0], {2.0f, 2.0f}, 0.4f);
  GridMap flat = body;
  for (std::size_t i = 0; i < flat.occupied.size(); ++i)
    if (flat.occupied[i]) flat.max_height[i] = 0.15f;
  const auto b = matcher.match(body), f = matcher.match(flat);
  ASSERT_FALSE(b.empty());
  EXPECT_GT(b[0].score, 0.6f);  // 1.75 m lies between the bank's statures
  const float flat_best = f.empty() ? 0.0f : f[0].score;
  EXPECT_LT(flat_best, 0.3f * b[0].score);
  EXPECT_LT(flat_best, MatchConfig{}.score_threshold);
}

TEST(BodyMatcher, TwoPeopleTwoDetections) {
  const BodyMatcher matcher(makeDefaultTemplateBank(0.02f), MatchConfig{});
  GridMap a = gridWithBody({1.75f, 1.0f}, standardPoses()[0], {1.0f, 1.0f}, 0.3f);
  addOccupied(a, gridWithBody({1.6f, 1.0f}, standardPoses()[2], {2.8f, 2.9f}, 2.0f));
  EXPECT_EQ(matcher.match(a).size(), 2u);
}

TEST(BodyMatcher, ScoresAreTheWholeGridsAtTheirPlacements) {
  // The search lays out the full-resolution level only around the placements it refines;
  // scoreAt() lays it out over the whole grid. Each detection's score must be scoreAt()'s at
  // its own placement, to the bit: two people, one beside a bench higher than any template
  // (occupied cells at the edge of what the refinement reads), with and without shadow credit.
  GridMap g = gridWithBody({1.75f, 1.0f}, standardPoses()[0], {1.0f, 1.1f}, 0.3f);
  addOccupied(g, gridWithBody({1.6f, 1.0f}, standardPoses()[2], {2.8f, 2.9f}, 2.0f));
  addBox(g, {0.2f, 1.6f}, {1.8f, 1.9f}, 0.5f);
  g.sensor_height = 0.8f;
  for (const float credit : {0.0f, 0.3f}) {
    MatchConfig config;
    config.occluded_credit = credit;
    const BodyMatcher matcher(makeDefaultTemplateBank(0.02f), config);
    const auto found = matcher.match(g);
    ASSERT_EQ(found.size(), 2u) << credit;
    for (const BodyMatch& m : found) {
      const BodyTemplate& t = matcher.bank().templates.at(static_cast<std::size_t>(m.template_index));
      const float rotation = m.heading - std::atan2(t.head.y() - t.feet.y(), t.head.x() - t.feet.x());
      const Eigen::Vector2f cell = g.toCell(m.center);
      EXPECT_EQ(m.score, matcher.scoreAt(g, m.template_index, rotation, std::round(cell.x()), std::round(cell.y())))
          << credit;
    }
  }
}

TEST(BodyMatcher, ThreadsGiveIdenticalResults) {
  MatchConfig one, two;
  two.threads = 2;
  const auto bank = makeDefaultTemplateBank(0.02f);
  GridMap a = gridWithBody({1.75f, 1.0f}, standardPoses()[4], {1.0f, 1.0f}, 1.3f);
  addOccupied(a, gridWithBody({1.8f, 1.1f}, standardPoses()[9], {2.8f, 2.9f}, 4.0f));
  const auto r1 = BodyMatcher(bank, one).match(a), r2 = BodyMatcher(bank, two).match(a);
  ASSERT_EQ(r1.size(), r2.size());
  for (std::size_t i = 0; i < r1.size(); ++i) {
    EXPECT_EQ(r1[i].score, r2[i].score);
    EXPECT_EQ(r1[i].center, r2[i].center);
  }
}

TEST(TemplateBank, SaveLoadRoundTrip) {
  const TemplateBank bank = makeDefaultTemplateBank(0.02f);
  const std::string path = ::testing::TempDir() + "/bank.txt";
  saveTemplateBank(bank, path);
  const TemplateBank back = loadTemplateBank(path);
  ASSERT_EQ(back.templates.size(), bank.templates.size());
  for (std::size_t i = 0; i < bank.templates.size(); ++i) {
    EXPECT_EQ(back.templates[i].name, bank.templates[i].name);
    EXPECT_EQ(back.templates[i].area(), bank.templates[i].area());
  }
}

TEST(TemplateBank, CommittedBankMatchesTheGenerator) {
  // data/templates.txt is written by `gppc templates --out data/templates.txt`.
  const TemplateBank committed = loadTemplateBank(std::string(GPPC_SOURCE_DIR) + "/data/templates.txt");
  const TemplateBank fresh = makeDefaultTemplateBank(committed.cell_size);
  ASSERT_EQ(committed.templates.size(), fresh.templates.size());
  for (std::size_t i = 0; i < fresh.templates.size(); ++i)
    EXPECT_NEAR(committed.templates[i].area(), fresh.templates[i].area(), 2) << fresh.templates[i].name;
}

TEST(BodyMatcher, SearchReachesTheExhaustiveBest) {
  // The search is coarse-to-fine around regions, and drops coarse placements far below the
  // threshold: compare it with every rotation and every position within 3 cells of the truth
  // for the template it chose. (scoreAt rebuilds the grid's levels per call: kept small.)
  const BodyMatcher matcher(makeDefaultTemplateBank(0.02f), MatchConfig{});
  for (const float heading : {0.4f, 4.1f}) {
    const Eigen::Vector2f centre(2.0f, 2.0f);
    const GridMap g = gridWithBody({1.7f, 1.1f}, standardPoses()[3], centre, heading);
    const auto found = matcher.match(g);
    ASSERT_EQ(found.size(), 1u);
    const Eigen::Vector2f cell = g.toCell(centre);
    float exhaustive = 0.0f;
    for (int a = 0; a < 72; ++a)
      for (int dr = -3; dr <= 3; ++dr)
        for (int dc = -3; dc <= 3; ++dc)
          exhaustive = std::max(exhaustive, matcher.scoreAt(g, found[0].template_index, a * 5.0f * float(M_PI) / 180.0f,
                                                            std::round(cell.x()) + dc, std::round(cell.y()) + dr));
    EXPECT_GE(found[0].score, exhaustive - 0.02f) << heading;
    EXPECT_LE(found[0].score, exhaustive + 1e-4f) << heading;
  }
}

TEST(BodyMatcher, SearchReachesTheExhaustiveBestBesideFurniture) {
  // The same beside a bench 0.55 m high, higher than any template, where the half-resolution
  // search may drop placements by the most their cells could earn (LevelMap::bound_prefix): an
  // exact bound, so the search must still reach the exhaustive best. (A cap that gives no
  // height credit at all still passes here; the pose and heading tests above catch it.)
  const BodyMatcher matcher(makeDefaultTemplateBank(0.02f), MatchConfig{});
  const Eigen::Vector2f centre(2.0f, 2.0f);
  GridMap g = gridWithBody({1.75f, 1.0f}, standardPoses()[0], centre, 0.3f);
  addBox(g, {1.2f, 2.55f}, {2.6f, 3.05f}, 0.55f);
  const auto found = matcher.match(g);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_LT((found[0].center - centre).norm(), 0.1f);
  // Every rotation within 30 degrees of the one found and every position within 3 cells
  // (scoreAt rebuilds the levels per call: the full circle would take ten seconds).
  const BodyTemplate& t = matcher.bank().templates.at(static_cast<std::size_t>(found[0].template_index));
  const float rotation = found[0].heading - std::atan2(t.head.y() - t.feet.y(), t.head.x() - t.feet.x());
  const Eigen::Vector2f cell = g.toCell(centre);
  float exhaustive = 0.0f;
  for (int a = -6; a <= 6; ++a)
    for (int dr = -3; dr <= 3; ++dr)
      for (int dc = -3; dc <= 3; ++dc)
        exhaustive = std::max(exhaustive, matcher.scoreAt(g, found[0].template_index, rotation + a * 5.0f * float(M_PI) / 180.0f,
                                                          std::round(cell.x()) + dc, std::round(cell.y()) + dr));
  EXPECT_GE(found[0].score, exhaustive - 0.02f);
  EXPECT_LE(found[0].score, exhaustive + 1e-4f);
}

namespace {

/// A 1.85 m supine body lying along the ray from a sensor 0.8 m up at the plane origin, its
/// centroid 2.5 m away, with the part of it more than 0.1 m from the centroid on the `hidden`
/// side (+1: away from the sensor, -1: toward it) unknown, as is the floor beyond it along the
/// body's corridor.
GridMap partSeenBody(float hidden, Eigen::Vector2f* centre) {
  const Eigen::Vector2f dir = Eigen::Vector2f(1.0f, 1.0f).normalized();
  *centre = 2.5f * dir;
  GridMap g = gridWithBody({1.85f, 1.0f}, standardPoses()[0], *centre, std::atan2(dir.y(), dir.x()));
  g.sensor_height = 0.8f;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const Eigen::Vector2f d = g.cellCenter(static_cast<float>(c), static_cast<float>(r)) - *centre;
      const float along = d.dot(dir), across = std::abs(d.x() * dir.y() - d.y() * dir.x());
      if (hidden * along > 0.1f && across < 0.5f) {
        const std::size_t i = g.index(c, r);
        g.occupied[i] = g.free[i] = 0, g.max_height[i] = 0.0f;
      }
    }
  return g;
}

}  // namespace

TEST(BodyMatcher, ABodysShadowCarriesItsFarPart) {
  // Seen from one end, a body shows its near part; the rest is in its shadow. Without credit
  // for the shadow the best template slides onto the near part; with it, it stays on the
  // body's centre.
  Eigen::Vector2f centre;
  const GridMap g = partSeenBody(+1.0f, &centre);
  MatchConfig config;
  config.occluded_credit = 0.3f;
  const auto with = BodyMatcher(makeDefaultTemplateBank(0.02f), config).match(g);
  config.occluded_credit = 0.0f;
  const auto without = BodyMatcher(makeDefaultTemplateBank(0.02f), config).match(g);
  ASSERT_EQ(with.size(), 1u);
  ASSERT_EQ(without.size(), 1u);
  const float error_with = (with[0].center - centre).norm(), error_without = (without[0].center - centre).norm();
  EXPECT_LT(error_with, 0.2f);
  EXPECT_LT(error_with, error_without - 0.05f);
  EXPECT_GT(with[0].score, without[0].score);
}

TEST(BodyMatcher, OnlyShadowsOfLowThingsEarnCredit) {
  const TemplateBank bank = makeDefaultTemplateBank(0.02f, std::vector<float>{1.85f});
  MatchConfig config;
  const BodyMatcher plain(bank, config);
  config.occluded_credit = 0.3f;
  const BodyMatcher crediting(bank, config);
  const auto scoreAtTruth = [&](const BodyMatcher& m, const GridMap& g, Eigen::Vector2f centre) {
    const Eigen::Vector2f axis = bank.templates[0].head - bank.templates[0].feet;
    const float rotation = float(M_PI) / 4.0f - std::atan2(axis.y(), axis.x());
    const Eigen::Vector2f cell = g.toCell(centre);
    return m.scoreAt(g, 0, rotation, std::round(cell.x()), std::round(cell.y()));
  };
  Eigen::Vector2f centre;
  // The hidden half away from the sensor lies in the body's shadow: it earns the credit.
  const GridMap far_hidden = partSeenBody(+1.0f, &centre);
  EXPECT_GT(scoreAtTruth(crediting, far_hidden, centre), scoreAtTruth(plain, far_hidden, centre) + 0.05f);
  // Hidden toward the sensor, it is in nobody's shadow (out of view): no credit.
  const GridMap near_hidden = partSeenBody(-1.0f, &centre);
  EXPECT_FLOAT_EQ(scoreAtTruth(crediting, near_hidden, centre), scoreAtTruth(plain, near_hidden, centre));
  // A body whose near half is as high as a table top casts no credited shadow.
  GridMap tall = far_hidden;
  for (std::size_t i = 0; i < tall.occupied.size(); ++i)
    if (tall.occupied[i]) tall.max_height[i] = 0.7f;
  EXPECT_FLOAT_EQ(scoreAtTruth(crediting, tall, centre), scoreAtTruth(plain, tall, centre));
}

TEST(BodyMatcher, AHalfSeenBodyAboveTheBarIsNotSkipped) {
  // Hidden toward the sensor (no shadow credit), 40 % of the body is unknown. Normalised by
  // its known cells, the seen part scores more than its share of occupied cells: set the bar
  // just above that share, and the search must not skip the template for having too few
  // occupied cells within reach (it once did: its bound was that share).
  TemplateBank bank = makeDefaultTemplateBank(0.02f, std::vector<float>{1.85f});
  bank.templates.resize(1);  // the body's own template: a shorter one could stand in for it
  Eigen::Vector2f centre;
  const GridMap g = partSeenBody(-1.0f, &centre);
  int occupied = 0;
  for (const auto o : g.occupied) occupied += o;
  const float share = static_cast<float>(occupied) / static_cast<float>(bank.templates[0].area());
  MatchConfig config;
  const Eigen::Vector2f axis = bank.templates[0].head - bank.templates[0].feet;
  const float rotation = float(M_PI) / 4.0f - std::atan2(axis.y(), axis.x());
  const Eigen::Vector2f cell = g.toCell(centre);
  const float at_truth = BodyMatcher(bank, config).scoreAt(g, 0, rotation, std::round(cell.x()), std::round(cell.y()));
  ASSERT_GT(at_truth, share + 0.05f) << "the case needs a score above the occupied share";
  config.score_threshold = share + 0.03f;
  const auto found = BodyMatcher(bank, config).match(g);
  ASSERT_EQ(found.size(), 1u) << "share " << share << ", score at the truth " << at_truth;
  EXPECT_GE(found[0].score, config.score_threshold);
  EXPECT_LT((found[0].center - centre).norm(), 0.5f);
}

namespace {

constexpr int kScoreUnits = 240, kCreditUnits = 120;  // body_matcher.cpp's first-pass units

/// creditBound() of cells of the given heights [mm], with the cumulative counts it reads.
float creditBoundOf(const std::vector<int>& heights, int top, float n) {
  const int bins = top + kCreditUnits + 2;
  std::vector<int> at_or_below(static_cast<std::size_t>(bins) + 1, 0);
  for (const int h : heights) ++at_or_below[static_cast<std::size_t>(std::clamp(h, 0, bins - 1)) + 1];
  for (int h = 0; h < bins; ++h) at_or_below[static_cast<std::size_t>(h) + 1] += at_or_below[static_cast<std::size_t>(h)];
  return detail::creditBound(at_or_below.data(), bins, static_cast<int>(heights.size()), top, n, 0.3f, kScoreUnits,
                             kCreditUnits);
}

}  // namespace

TEST(CreditBound, IsTheBestSubsetsBoundByBruteForce) {
  // Every x, the x best credits' sum over sqrt(n max(x, 0.3 n)), the best of them: the bound
  // may exceed it only where 0.3 n falls between two counts (it evaluates the bound there).
  std::mt19937 rng(77);
  std::uniform_int_distribution<int> height(0, 900), top(150, 550), count(0, 600), size(100, 1500);
  for (int trial = 0; trial < 300; ++trial) {
    const int t = top(rng);
    const float n = static_cast<float>(size(rng));
    std::vector<int> heights(static_cast<std::size_t>(count(rng)));
    for (int& h : heights) h = trial % 3 ? height(rng) : t + height(rng) % 200;  // many just above the top
    std::vector<float> credit;
    for (const int h : heights)
      credit.push_back(static_cast<float>(kScoreUnits - std::clamp(h - t, 0, kCreditUnits)) / kScoreUnits);
    std::sort(credit.begin(), credit.end(), std::greater<>());
    float brute = 0.0f, sum = 0.0f;
    for (std::size_t x = 1; x <= credit.size(); ++x) {
      sum += credit[x - 1];
      brute = std::max(brute, sum / std::sqrt(n * std::max(static_cast<float>(x), 0.3f * n)));
    }
    const float bound = creditBoundOf(heights, t, n);
    ASSERT_GE(bound, brute - 1e-5f) << trial;
    ASSERT_LE(bound, brute + 1.0f / std::sqrt(0.3f * n * n) + 1e-5f) << trial;
  }
}

TEST(CreditBound, BoundsTheMatchersScoresOverHighThings) {
  // Over a body raised 4 and 10 cm above its template's heights and over a box 0.6 m high
  // (0.7 by 0.5 m), no
  // placement of the template, at any rotation and position near the object, scores above the
  // bound of the object's cells (the bound with the rotations' cell count a few percent under
  // the template's: they resample it). With the box the bound is under the default bar, which
  // is what lets the search skip such things.
  TemplateBank bank = makeDefaultTemplateBank(0.02f, std::vector<float>{1.75f});
  bank.templates.resize(1);
  const BodyTemplate& t = bank.templates[0];
  const BodyMatcher matcher(bank, MatchConfig{});
  const float highest = *std::max_element(t.height.begin(), t.height.end());
  const int top = static_cast<int>(std::lround(highest / 0.001f));
  const float n = 0.97f * static_cast<float>(t.area());
  const Eigen::Vector2f centre(2.0f, 2.0f);
  const GridMap body = gridWithBody({1.75f, 1.0f}, standardPoses()[0], centre, 0.7f);
  GridMap box = body;
  for (std::size_t i = 0; i < box.occupied.size(); ++i) box.occupied[i] = 0, box.free[i] = 1, box.max_height[i] = 0;
  for (int r = 0; r < box.rows; ++r)
    for (int c = 0; c < box.cols; ++c) {
      const Eigen::Vector2f p = box.cellCenter(static_cast<float>(c), static_cast<float>(r)) - centre;
      if (std::abs(p.x()) < 0.35f && std::abs(p.y()) < 0.25f)
        box.occupied[box.index(c, r)] = 1, box.free[box.index(c, r)] = 0, box.max_height[box.index(c, r)] = 0.6f;
    }
  for (const float raise : {0.04f, 0.10f, -1.0f}) {
    SCOPED_TRACE(raise);
    GridMap g = raise < 0.0f ? box : body;
    std::vector<int> heights;
    for (std::size_t i = 0; i < g.occupied.size(); ++i)
      if (g.occupied[i]) {
        if (raise > 0.0f) g.max_height[i] += raise;
        heights.push_back(static_cast<int>(std::lround(g.max_height[i] / 0.001f)));
      }
    const float bound = creditBoundOf(heights, top, n);
    const Eigen::Vector2f cell = g.toCell(centre);
    float best = 0.0f;
    for (int a = 0; a < 72; a += 4)  // every 20 deg and 4 cm (scoreAt builds the levels each call)
      for (int dr = -2; dr <= 2; dr += 2)
        for (int dc = -2; dc <= 2; dc += 2)
          best = std::max(best, matcher.scoreAt(g, 0, a * 5.0f * float(M_PI) / 180.0f, std::round(cell.x()) + dc,
                                                std::round(cell.y()) + dr));
    EXPECT_LE(best, bound) << "bound " << bound;
    if (raise > 0.0f) EXPECT_GT(best, 0.5f * bound) << "bound " << bound;  // near the scores, not vacuous
    else EXPECT_LT(bound, MatchConfig{}.score_threshold);  // (a flat box scores nothing: no relief)
  }
}

TEST(BodyMatcher, RefusesATemplateTooLargeForItsCounts) {
  // The half-resolution bound counts a placement's known and occupied cells in 16 bits each: a
  // template (a custom bank's) of 65,536 or more half-resolution cells with its ring is refused,
  // one a little under that is taken.
  const auto square = [](int side) {
    BodyTemplate t;
    t.name = "slab";
    t.cols = t.rows = side;
    t.height.assign(static_cast<std::size_t>(side) * side, 0.2f);
    t.length = t.width = 0.02f * static_cast<float>(side);
    t.head = {0.01f * static_cast<float>(side), 0.0f}, t.feet = -t.head;
    return t;
  };
  MatchConfig config;
  config.angle_step_deg = 90.0f;  // four rotations: building the bank stays quick
  // 512 cells a side: 256 at half resolution, 65,536 cells before the ring.
  EXPECT_THROW((BodyMatcher(TemplateBank{0.02f, {square(512)}}, config)), InvalidArgument);
  // 480: 240 a side, with a ring of two cells 244 x 244 = 59,536.
  EXPECT_NO_THROW((BodyMatcher(TemplateBank{0.02f, {square(480)}}, config)));
}

TEST(TemplateBank, StaturesChooseTheBodies) {
  const TemplateBank tall = makeDefaultTemplateBank(0.02f, std::vector<float>{1.85f});
  const TemplateBank both = makeDefaultTemplateBank(0.02f);
  ASSERT_EQ(2 * tall.templates.size(), both.templates.size());
  for (std::size_t i = 0; i < tall.templates.size(); ++i) {
    EXPECT_EQ(tall.templates[i].name, both.templates[i + tall.templates.size()].name);
    EXPECT_NEAR(tall.templates[i].length, both.templates[i + tall.templates.size()].length, 1e-6f);
  }
  EXPECT_THROW((void)makeDefaultTemplateBank(0.02f, std::vector<float>{3.0f}), InvalidArgument);
  // data/templates_lidar.txt is written by `gppc templates --statures 1.85 --out ...`.
  const TemplateBank committed = loadTemplateBank(std::string(GPPC_SOURCE_DIR) + "/data/templates_lidar.txt");
  ASSERT_EQ(committed.templates.size(), tall.templates.size());
  for (std::size_t i = 0; i < tall.templates.size(); ++i)
    EXPECT_NEAR(committed.templates[i].area(), tall.templates[i].area(), 2) << tall.templates[i].name;
}


TEST(BodyMatcher, ABodyInPiecesIsSearchedWholeWhateverElseIsInView) {
  // A body whose waist returned nothing lies in two pieces, searched together as a group. A
  // flat slab elsewhere with as many cells as the two pieces together must not hide the group.
  const Eigen::Vector2f centre(1.3f, 2.0f);
  GridMap g = gridWithBody({1.75f, 1.0f}, standardPoses()[0], centre, 0.0f);
  int body_cells = 0;
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const std::size_t i = g.index(c, r);
      const Eigen::Vector2f p = g.cellCenter(static_cast<float>(c), static_cast<float>(r));
      if (g.occupied[i] && std::abs(p.x() - centre.x()) < 0.2f) g.occupied[i] = 0, g.max_height[i] = 0.0f;
      body_cells += g.occupied[i];
    }
  // The slab: rows of 20 cells (0.4 m) at x = 3.0-3.4 m, as many cells as the body's pieces.
  for (int k = 0; k < body_cells; ++k) {
    const std::size_t i = g.index(150 + k % 20, 20 + k / 20);
    g.occupied[i] = 1, g.free[i] = 0, g.max_height[i] = 0.1f;
  }
  const BodyMatcher matcher(makeDefaultTemplateBank(0.02f), MatchConfig{});
  const auto found = matcher.match(g);
  ASSERT_FALSE(found.empty());
  EXPECT_LT((found[0].center - centre).norm(), 0.15f);
}

TEST(BodyMatcher, CellsOffTheGridAreUnknown) {
  // A body cut by the grid's left edge, and the same grid extended by unknown cells: the
  // matcher reads the cells beyond an edge as unknown, both within the margin its level maps
  // keep around the grid and, for placements farther out, beyond it.
  const TemplateBank bank = makeDefaultTemplateBank(0.02f, std::vector<float>{1.85f});
  const BodyMatcher matcher(bank, MatchConfig{});
  const Eigen::Vector2f centre(0.5f, 2.0f);  // 0.4 m of the 1.85 m body lies off the grid
  const GridMap cut = gridWithBody({1.85f, 1.0f}, standardPoses()[0], centre, 0.0f);
  constexpr int kExtra = 150;  // 3 m of unknown floor
  GridMap wide = cut;
  wide.cols = cut.cols + kExtra;
  wide.origin_u = cut.origin_u - kExtra * cut.cell_size;
  const std::size_t cells = static_cast<std::size_t>(wide.cols) * wide.rows;
  wide.occupied.assign(cells, 0), wide.free.assign(cells, 0), wide.max_height.assign(cells, 0.0f);
  for (int r = 0; r < cut.rows; ++r)
    for (int c = 0; c < cut.cols; ++c) {
      wide.occupied[wide.index(c + kExtra, r)] = cut.occupied[cut.index(c, r)];
      wide.free[wide.index(c + kExtra, r)] = cut.free[cut.index(c, r)];
      wide.max_height[wide.index(c + kExtra, r)] = cut.max_height[cut.index(c, r)];
    }
  const auto in_cut = matcher.match(cut), in_wide = matcher.match(wide);
  ASSERT_EQ(in_cut.size(), 1u);
  ASSERT_EQ(in_wide.size(), 1u);
  EXPECT_LT((in_cut[0].center - in_wide[0].center).norm(), 0.03f);
  EXPECT_NEAR(in_cut[0].score, in_wide[0].score, 0.01f);
  EXPECT_LT((in_cut[0].center - centre).norm(), 0.25f);
  // Placements whose centre lies off the grid, where the template's end overlaps the body:
  // within the margin (-10, -20) and beyond it (-40, where the placement reads cells off the
  // margin one by one, and nothing of the body is under enough of it to score). The closing of
  // sparse rows (the full-resolution level) erodes as if beyond the edge were occupied, which
  // moves these scores by a few 1e-4.
  const float row = std::round(cut.toCell(centre).y());
  for (const int col : {-10, -20, -40}) {
    const float score = matcher.scoreAt(cut, 0, 0.0f, float(col), row);
    EXPECT_NEAR(score, matcher.scoreAt(wide, 0, 0.0f, float(col + kExtra), row), 2e-3f) << "col " << col;
    if (col > -40) EXPECT_GT(score, 0.02f) << "col " << col;
  }
}

TEST(BodyMatcher, TheSearchWindowScoresAsTheWholeGrid) {
  // The matcher builds its levels over the cells that the search around the seeds can reach,
  // not over the whole grid (a LiDAR's grid is mostly empty floor). A 10 m grid, a body 5 m
  // from the sensor seen from its far half, and a low bar 2.1 m nearer the sensor: too small
  // to be searched itself, outside the window, its shadow still falls on the body's hidden
  // near half. The search must report the score of the whole grid at its placement.
  const float cell = 0.02f;
  const TemplateBank bank = makeDefaultTemplateBank(cell, std::vector<float>{1.85f});
  const BodyTemplate& supine = bank.templates[0];
  GridMap g;
  g.cell_size = cell;
  g.cols = g.rows = 500;
  g.origin_u = -1.0f, g.origin_v = -5.0f;  // the sensor's foot (the plane origin) at cell (50, 250)
  g.sensor_height = 0.8f;
  g.occupied.assign(500 * 500, 0);
  g.free.assign(500 * 500, 1);
  g.max_height.assign(500 * 500, 0.0f);
  const Eigen::Vector2f dir = Eigen::Vector2f::UnitX();
  const Eigen::Vector2f centre = 5.0f * dir;
  const Eigen::Vector2f axis = supine.head - supine.feet;
  const float rotation = std::atan2(dir.y(), dir.x()) - std::atan2(axis.y(), axis.x());
  const Eigen::Matrix2f R = Eigen::Rotation2Df(-rotation).toRotationMatrix();
  const auto withBar = [&](bool bar) {
    GridMap m = g;
    for (int r = 0; r < m.rows; ++r)
      for (int c = 0; c < m.cols; ++c) {
        const Eigen::Vector2f d = m.cellCenter(static_cast<float>(c), static_cast<float>(r)) - centre;
        const float along = d.dot(dir), across = std::abs(d.x() * dir.y() - d.y() * dir.x());
        const std::size_t i = m.index(c, r);
        // The body's near half and the floor toward the sensor are unknown, up to the bar.
        if (along < -0.1f && along > -2.2f && across < 0.5f) m.free[i] = 0;
        const Eigen::Vector2f q = R * d / cell;
        const int tc = static_cast<int>(std::lround(q.x())) + supine.cols / 2;
        const int tr = static_cast<int>(std::lround(q.y())) + supine.rows / 2;
        if (along >= -0.1f && tc >= 0 && tr >= 0 && tc < supine.cols && tr < supine.rows) {
          const float h = supine.height[static_cast<std::size_t>(tr) * supine.cols + tc];
          if (h > 0.0f) m.occupied[i] = 1, m.free[i] = 0, m.max_height[i] = h;
        }
        if (bar && std::abs(along + 2.1f) < 0.05f && across < 0.25f)  // 0.1 x 0.5 m, 0.35 m high
          m.occupied[i] = 1, m.free[i] = 0, m.max_height[i] = 0.35f;
      }
    return m;
  };
  MatchConfig config;
  config.occluded_credit = 0.3f;
  const BodyMatcher matcher(bank, config);
  const GridMap with_bar = withBar(true), without_bar = withBar(false);
  const auto found = matcher.match(with_bar);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_LT((found[0].center - centre).norm(), 0.3f);
  const BodyTemplate& t = bank.templates[static_cast<std::size_t>(found[0].template_index)];
  const Eigen::Vector2f t_axis = t.head - t.feet;
  const float found_rotation = found[0].heading - std::atan2(t_axis.y(), t_axis.x());
  const Eigen::Vector2f at = with_bar.toCell(found[0].center);
  const float whole = matcher.scoreAt(with_bar, found[0].template_index, found_rotation, std::round(at.x()),
                                      std::round(at.y()));
  EXPECT_NEAR(found[0].score, whole, 1e-6f);
  // The bar's shadow counts at that placement: without the bar it scores less.
  const float no_shadow = matcher.scoreAt(without_bar, found[0].template_index, found_rotation,
                                          std::round(at.x()), std::round(at.y()));
  EXPECT_GT(whole, no_shadow + 0.02f);
}

TEST(BodyMatcher, TheSearchsScoresAreTheReferenceScores) {
  // The search sums the first part of each score in whole units, its heights rounded to the
  // millimetre (see kScoreUnits in body_matcher.cpp); referenceScoreAt() works the same score
  // out cell by cell in floating point. Heights with seeded sub-millimetre noise, a body part
  // seen and part hidden, with and without shadow credit, placements on the body, off it and
  // across the grid's edge.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> noise(-0.004f, 0.004f);
  Eigen::Vector2f centre;
  GridMap g = partSeenBody(1.0f, &centre);
  for (std::size_t i = 0; i < g.max_height.size(); ++i)
    if (g.occupied[i]) g.max_height[i] = std::max(0.0f, g.max_height[i] + noise(rng));
  const TemplateBank bank = makeDefaultTemplateBank(0.02f, std::vector<float>{1.85f});
  for (const bool avx2 : {false, true})  // each kernel of the first pass (ComputeConfig)
  for (const float credit : {0.0f, 0.3f}) {
    SCOPED_TRACE(avx2 ? "AVX2 where the CPU has it" : "baseline");
    MatchConfig config;
    config.occluded_credit = credit;
    const BodyMatcher matcher(bank, config, ComputeConfig{avx2});
    const Eigen::Vector2f cell = g.toCell(centre);
    float worst = 0.0f, total = 0.0f, best = 0.0f;
    int placements = 0;
    for (int t = 0; t < 3; ++t)
      for (int a = 0; a < 72; a += 9)
        for (const Eigen::Vector2f at : {Eigen::Vector2f(cell.x(), cell.y()), Eigen::Vector2f(cell.x() + 7, cell.y() - 4),
                                         Eigen::Vector2f(cell.x() - 20, cell.y() + 12), Eigen::Vector2f(3.0f, cell.y())}) {
          const float rotation = static_cast<float>(a) * 5.0f * float(M_PI) / 180.0f;
          const float fast = matcher.scoreAt(g, t, rotation, std::round(at.x()), std::round(at.y()));
          const float exact = matcher.referenceScoreAt(g, t, rotation, std::round(at.x()), std::round(at.y()));
          worst = std::max(worst, std::abs(fast - exact));
          total += std::abs(fast - exact), best = std::max(best, exact);
          ++placements;
        }
    EXPECT_GT(best, 0.5f) << "credit " << credit;  // the body is among the placements
    EXPECT_LT(worst, 3e-4f) << "credit " << credit;
    EXPECT_LT(total / static_cast<float>(placements), 2e-5f) << "credit " << credit;
  }
}

TEST(BodyMatcher, AGridWhoseLayersDoNotFitItsSizeIsRejected) {
  // A GridMap built by hand: every layer must hold cols x rows cells (the levels read them all).
  const BodyMatcher matcher(makeDefaultTemplateBank(0.02f, std::vector<float>{1.85f}), MatchConfig{});
  GridMap g = gridWithBody({1.0f, 1.0f}, standardPoses()[0], Eigen::Vector2f(0.5f, 0.5f), 0.0f);
  ASSERT_NO_THROW((void)matcher.match(g));
  GridMap short_heights = g;
  short_heights.max_height.pop_back();
  EXPECT_THROW((void)matcher.match(short_heights), InvalidArgument);
  GridMap wider = g;
  wider.cols += 1;
  EXPECT_THROW((void)matcher.match(wider), InvalidArgument);
  GridMap negative = g;
  negative.rows = -g.rows;
  EXPECT_THROW((void)matcher.match(negative), InvalidArgument);
}

TEST(BodyMatcher, AGridWithAHeightThatIsNotFiniteIsRejected) {
  // A GridMap built by hand with an infinite or NaN height where the search reads: NaN scores
  // (or an infinite height for a cell the closing fills) unless it is rejected. An occupied
  // cell of the body, and a free cell beside it.
  const BodyMatcher matcher(makeDefaultTemplateBank(0.02f, std::vector<float>{1.85f}), MatchConfig{});
  const GridMap g = gridWithBody({1.85f, 1.0f}, standardPoses()[0], Eigen::Vector2f(2.0f, 2.0f), 0.0f);
  ASSERT_EQ(matcher.match(g).size(), 1u);
  const Eigen::Vector2f centre = g.toCell({2.0f, 2.0f});
  const int c = static_cast<int>(std::lround(centre.x())), r = static_cast<int>(std::lround(centre.y()));
  ASSERT_EQ(g.occupied[g.index(c, r)], 1);
  for (const float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    GridMap body = g;
    body.max_height[body.index(c, r)] = bad;
    EXPECT_THROW((void)matcher.match(body), InvalidArgument) << bad;
    EXPECT_THROW((void)matcher.scoreAt(body, 0, 0.0f, centre.x(), centre.y()), InvalidArgument) << bad;
    GridMap beside = g;
    const std::size_t i = beside.index(c, r - 20);  // 40 cm off the axis: past the body's side
    ASSERT_EQ(beside.occupied[i], 0);
    beside.max_height[i] = bad;
    EXPECT_THROW((void)matcher.match(beside), InvalidArgument) << bad;
  }
}

TEST(BodyMatcher, HalfResolutionScoresAreTheReferenceScores) {
  // The coarse search's level counts a placement's ring from prefix sums (the occupied cells of
  // the body and ring's runs less the body's), not from its ring's cells; referenceScoreAt()
  // counts them cell by cell, on a half-resolution level built cell by cell (the search's is
  // built eight cells at a time). A body with a box against its side and another across its feet,
  // so that the ring holds occupied cells; placements on the body, beside it and over a box,
  // with and without shadow credit.
  const Eigen::Vector2f centre(2.0f, 2.0f);
  GridMap g = gridWithBody({1.85f, 1.0f}, standardPoses()[0], centre, 0.0f);
  addBox(g, {1.4f, 2.3f}, {2.4f, 2.6f}, 0.25f);   // along the body's side, touching it
  addBox(g, {2.95f, 1.6f}, {3.3f, 2.4f}, 0.35f);  // across the end of the body
  // Along the other side, floor seen in patches (every cell of a diagonal in three unseen), so
  // that half-resolution cells hold one, two or three free cells of four.
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const Eigen::Vector2f p = g.cellCenter(static_cast<float>(c), static_cast<float>(r));
      const std::size_t i = g.index(c, r);
      if (p.x() > 1.2f && p.x() < 2.8f && p.y() > 1.45f && p.y() < 1.75f && !g.occupied[i] && (c + r) % 3 == 0)
        g.free[i] = 0;
    }
  const TemplateBank bank = makeDefaultTemplateBank(0.02f, std::vector<float>{1.85f});
  const Eigen::Vector2f cell = g.toCell(centre);
  for (const bool avx2 : {false, true})  // each kernel of the first pass (ComputeConfig)
  for (const float credit : {0.0f, 0.3f}) {
    SCOPED_TRACE(avx2 ? "AVX2 where the CPU has it" : "baseline");
    MatchConfig config;
    config.occluded_credit = credit;
    const BodyMatcher matcher(bank, config, ComputeConfig{avx2});
    float worst = 0.0f, best = 0.0f;
    for (int t = 0; t < 4; ++t)
      for (int a = 0; a < 72; a += 9)
        for (const Eigen::Vector2f at : {cell, Eigen::Vector2f(cell.x() + 6, cell.y() + 9),
                                         Eigen::Vector2f(cell.x() - 10, cell.y() - 4), g.toCell({3.1f, 2.0f})}) {
          const float rotation = static_cast<float>(a) * 5.0f * float(M_PI) / 180.0f;
          const auto half = BodyMatcher::Level::kHalf;
          const float fast = matcher.scoreAt(g, t, rotation, std::round(at.x()), std::round(at.y()), half);
          const float exact = matcher.referenceScoreAt(g, t, rotation, std::round(at.x()), std::round(at.y()), half);
          worst = std::max(worst, std::abs(fast - exact));
          best = std::max(best, exact);
        }
    EXPECT_GT(best, 0.4f) << "credit " << credit;  // the body is among the placements
    EXPECT_LT(worst, 3e-4f) << "credit " << credit;
  }
}
