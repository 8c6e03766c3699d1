#include "gppc/body_model.hpp"

#include <algorithm>
#include <cmath>

namespace gppc {

namespace {

constexpr float kDeg = static_cast<float>(M_PI) / 180.0f;

/// Unit direction in the floor plane at `angle` [deg] from the feet direction (-x), turned
/// toward +y when side = +1 and toward -y when side = -1.
Eigen::Vector3f limbDirection(float angle, float side) {
  return {-std::cos(angle * kDeg), side * std::sin(angle * kDeg), 0.0f};
}

Eigen::Vector3f rotateZ(const Eigen::Vector3f& p, const Eigen::Vector3f& pivot, float angle) {
  const float c = std::cos(angle * kDeg), s = std::sin(angle * kDeg);
  const Eigen::Vector3f q = p - pivot;
  return pivot + Eigen::Vector3f(c * q.x() - s * q.y(), s * q.x() + c * q.y(), q.z());
}

}  // namespace

PosedBody poseBody(const BodyShape& shape, const BodyPose& pose) {
  // Segment lengths and radii as fractions of stature (after Drillis and Contini's
  // anthropometric ratios), girths scaled by build. The hip joints are at x = 0.
  const float S = shape.stature;
  const float g = shape.build;
  const bool side = pose.lying == Lying::kSide;
  PosedBody body;
  std::vector<Capsule> upper;  // turned by trunk_bend
  std::vector<Capsule>& lower = body.capsules;

  // Trunk: two parallel capsules side by side (supine, prone), stacked when on the side.
  const auto trunk = [&](float x0, float x1, float offset, float radius, std::vector<Capsule>& out) {
    for (float s : {-1.0f, 1.0f}) {
      const Eigen::Vector3f shift =
          side ? Eigen::Vector3f(0, 0, radius + offset + s * offset)
               : Eigen::Vector3f(0, s * offset, radius);
      out.push_back({Eigen::Vector3f(x0, 0, 0) + shift, Eigen::Vector3f(x1, 0, 0) + shift, radius});
    }
  };
  const float r_chest = 0.068f * S * g, r_belly = 0.062f * S * g;
  trunk(-0.03f * S, 0.14f * S, 0.045f * S, r_belly, lower);
  trunk(0.14f * S, 0.275f * S, 0.055f * S, r_chest, upper);
  const float neck_z = side ? r_chest + 0.055f * S : 0.045f * S;
  upper.push_back({{0.29f * S, 0, neck_z}, {0.385f * S, 0, neck_z}, 0.028f * S * g});
  const float r_head = 0.05f * S;
  const float head_z = side ? r_head + 0.02f * S : r_head;
  upper.push_back({{0.385f * S, 0, head_z}, {0.425f * S, 0, head_z}, r_head});

  // Arms: right (index 0) and left; on the side, lower (0) and upper arm, both toward front.
  const float r_upper_arm = 0.032f * S * g, r_forearm = 0.026f * S * g, r_hand = 0.02f * S;
  for (int i = 0; i < 2; ++i) {
    const float s = side ? 1.0f : (i == 0 ? -1.0f : 1.0f);
    const Eigen::Vector3f shoulder =
        side ? Eigen::Vector3f(0.265f * S, 0.04f * S, r_upper_arm + (i == 0 ? 0.0f : 0.08f * S))
             : Eigen::Vector3f(0.265f * S, s * 0.11f * S, r_upper_arm);
    const Eigen::Vector3f elbow = shoulder + 0.186f * S * limbDirection(pose.shoulder[i], s);
    const Eigen::Vector3f wrist =
        elbow + 0.146f * S * limbDirection(pose.shoulder[i] - pose.elbow[i], s);
    const Eigen::Vector3f fingers =
        wrist + 0.09f * S * limbDirection(pose.shoulder[i] - pose.elbow[i], s);
    upper.push_back({shoulder, elbow, r_upper_arm});
    upper.push_back({elbow, wrist, r_forearm});
    upper.push_back({wrist, fingers, r_hand});
  }
  const Eigen::Vector3f waist(0.12f * S, 0, 0);
  for (Capsule c : upper) {
    c.a = rotateZ(c.a, waist, pose.trunk_bend);
    c.b = rotateZ(c.b, waist, pose.trunk_bend);
    body.capsules.push_back(c);
  }
  body.head = rotateZ({0.405f * S, 0, 0}, waist, pose.trunk_bend).head<2>();

  // Legs: right (0) and left; on the side, lower (0) and upper leg, flexing toward the front.
  const float r_thigh = 0.05f * S * g, r_shin = 0.033f * S * g, r_foot = 0.026f * S;
  const float L_thigh = 0.245f * S, L_shin = 0.246f * S;
  Eigen::Vector2f ankles = Eigen::Vector2f::Zero();
  for (int i = 0; i < 2; ++i) {
    const float s = side ? 1.0f : (i == 0 ? -1.0f : 1.0f);
    const bool stacked = side && i == 1 && std::abs(pose.hip[1] - pose.hip[0]) < 20.0f;
    const Eigen::Vector3f hip =
        side ? Eigen::Vector3f(0, 0, r_thigh + (stacked ? 0.1f * S : 0.0f))
             : Eigen::Vector3f(0, s * 0.05f * S, r_thigh);
    const Eigen::Vector3f thigh_dir = limbDirection(pose.hip[i], s);
    Eigen::Vector3f knee, ankle;
    if (!side && pose.knee_lift > 0.0f) {
      // Knees raised, soles on the floor: the thigh rises, the shin comes down to the floor.
      const float lift = pose.knee_lift * kDeg;
      knee = hip + L_thigh * (std::cos(lift) * thigh_dir + Eigen::Vector3f(0, 0, std::sin(lift)));
      const float drop = std::min(knee.z() - r_shin, 0.95f * L_shin);
      ankle = knee + std::sqrt(L_shin * L_shin - drop * drop) * thigh_dir;
      ankle.z() = knee.z() - drop;
    } else {
      knee = hip + L_thigh * thigh_dir;
      knee.z() = side ? hip.z() : r_thigh;  // the thigh rests on the floor
      ankle = knee + L_shin * limbDirection(pose.hip[i] - pose.knee[i], s);
      ankle.z() = side ? hip.z() * 0.8f + 0.2f * r_shin : r_shin;
    }
    Eigen::Vector3f toes;
    if (side) {
      const Eigen::Vector3f shin_dir = (ankle - knee).normalized();
      toes = ankle + 0.11f * S * Eigen::Vector3f(shin_dir.y(), -shin_dir.x(), 0.0f);
    } else if (pose.lying == Lying::kProne) {
      toes = ankle + Eigen::Vector3f(-0.11f * S, 0, 0);
    } else {
      toes = ankle + Eigen::Vector3f(-0.03f * S, 0, 0.10f * S);  // supine: toes point up
    }
    body.capsules.push_back({hip, knee, r_thigh});
    body.capsules.push_back({knee, ankle, r_shin});
    body.capsules.push_back({ankle, toes, r_foot});
    ankles += ankle.head<2>();
  }
  body.feet = ankles / 2.0f;
  return body;
}

const std::vector<BodyPose>& standardPoses() {
  static const std::vector<BodyPose> poses = [] {
    std::vector<BodyPose> p;
    const auto add = [&](BodyPose pose) { p.push_back(std::move(pose)); };
    add({"supine", Lying::kSupine, 0, {10, 10}, {0, 0}, {4, 4}, {0, 0}, 0});
    add({"supine_arms_out", Lying::kSupine, 0, {85, 95}, {10, 0}, {10, 12}, {0, 0}, 0});
    add({"supine_arms_up", Lying::kSupine, 0, {165, 170}, {0, 0}, {3, 3}, {0, 0}, 0});
    add({"supine_spread", Lying::kSupine, 0, {120, 125}, {0, 0}, {25, 25}, {0, 0}, 0});
    add({"supine_star", Lying::kSupine, 0, {88, 92}, {0, 0}, {22, 22}, {0, 0}, 0});
    add({"supine_knees_up", Lying::kSupine, 0, {15, 15}, {60, 50}, {8, 8}, {0, 0}, 45});
    // Seen in the real Kinect v2 clouds of ../shared/data/real-fallen-dev: legs together, and
    // one knee bent out flat on the floor.
    add({"supine_together", Lying::kSupine, 0, {5, 5}, {0, 0}, {0, 0}, {0, 0}, 0});
    add({"supine_frog", Lying::kSupine, 0, {15, 10}, {0, 0}, {50, 4}, {110, 0}, 0});
    add({"supine_limbs_apart", Lying::kSupine, 0, {45, 45}, {0, 0}, {15, 15}, {0, 0}, 0});
    add({"prone", Lying::kProne, 0, {12, 12}, {0, 0}, {5, 5}, {0, 0}, 0});
    add({"prone_arms_up", Lying::kProne, 0, {150, 150}, {20, 20}, {8, 8}, {0, 0}, 0});
    add({"prone_limbs_apart", Lying::kProne, 0, {45, 45}, {0, 0}, {15, 15}, {0, 0}, 0});
    add({"side", Lying::kSide, 0, {30, 40}, {20, 20}, {5, 5}, {5, 5}, 0});
    add({"side_knees_bent", Lying::kSide, 10, {60, 70}, {60, 60}, {45, 50}, {70, 70}, 0});
    add({"recovery", Lying::kSide, 0, {100, 80}, {0, 100}, {10, 90}, {10, 90}, 0});
    add({"curled", Lying::kSide, 30, {80, 80}, {110, 110}, {95, 100}, {115, 120}, 0});
    return p;
  }();
  return poses;
}

Eigen::Vector2f Footprint::centroid() const {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      if (height[static_cast<std::size_t>(r) * cols + c] > 0.0f) {
        sum += Eigen::Vector2d(c + 0.5, r + 0.5);
        ++n;
      }
  if (n == 0) return lo;
  return lo + (sum / n).cast<float>() * cell;
}

int Footprint::area() const {
  return static_cast<int>(std::count_if(height.begin(), height.end(), [](float h) { return h > 0; }));
}

Footprint Footprint::covering(const Eigen::Vector2f& lo, const Eigen::Vector2f& hi, float cell) {
  Footprint fp;
  fp.cell = cell;
  fp.lo = (lo / cell).array().floor().matrix() * cell - Eigen::Vector2f::Constant(cell);
  fp.cols = static_cast<int>(std::ceil((hi.x() - fp.lo.x()) / cell)) + 1;
  fp.rows = static_cast<int>(std::ceil((hi.y() - fp.lo.y()) / cell)) + 1;
  fp.height.assign(static_cast<std::size_t>(fp.cols) * fp.rows, 0.0f);
  return fp;
}

Footprint rasterizeFootprint(const std::vector<Capsule>& capsules, float cell) {
  if (capsules.empty()) {
    Footprint none;
    none.cell = cell;
    return none;
  }
  Eigen::Vector2f lo(1e9f, 1e9f), hi(-1e9f, -1e9f);
  for (const auto& c : capsules) {
    lo = lo.cwiseMin(c.a.head<2>().cwiseMin(c.b.head<2>()) - Eigen::Vector2f::Constant(c.radius));
    hi = hi.cwiseMax(c.a.head<2>().cwiseMax(c.b.head<2>()) + Eigen::Vector2f::Constant(c.radius));
  }
  Footprint fp = Footprint::covering(lo, hi, cell);
  for (const auto& c : capsules) {
    const Eigen::Vector2f a = c.a.head<2>(), ab = c.b.head<2>() - a;
    const float len2 = ab.squaredNorm();
    const int c0 = std::max(0, static_cast<int>((std::min(c.a.x(), c.b.x()) - c.radius - fp.lo.x()) / cell));
    const int c1 = std::min(fp.cols - 1, static_cast<int>((std::max(c.a.x(), c.b.x()) + c.radius - fp.lo.x()) / cell) + 1);
    const int r0 = std::max(0, static_cast<int>((std::min(c.a.y(), c.b.y()) - c.radius - fp.lo.y()) / cell));
    const int r1 = std::min(fp.rows - 1, static_cast<int>((std::max(c.a.y(), c.b.y()) + c.radius - fp.lo.y()) / cell) + 1);
    for (int r = r0; r <= r1; ++r)
      for (int col = c0; col <= c1; ++col) {
        const Eigen::Vector2f q = fp.lo + Eigen::Vector2f(col + 0.5f, r + 0.5f) * cell;
        const float t = len2 > 0 ? std::clamp((q - a).dot(ab) / len2, 0.0f, 1.0f) : 0.0f;
        const float d2 = (q - a - t * ab).squaredNorm();
        if (d2 > c.radius * c.radius) continue;
        // Top of the swept sphere above q (exact for capsules parallel to the floor).
        const float top = c.a.z() + t * (c.b.z() - c.a.z()) + std::sqrt(c.radius * c.radius - d2);
        float& h = fp.height[static_cast<std::size_t>(r) * fp.cols + col];
        h = std::max(h, top);
      }
  }
  return fp;
}

}  // namespace gppc
