// An articulated human body of capsules, posed lying on the floor. The template bank is
// rendered from it, and the simulator places it in scenes, so both share one geometry.
#pragma once

#include <string>
#include <vector>

#include "gppc/types.hpp"

namespace gppc {

/// A segment swept by a sphere: all points within `radius` of the segment a-b.
struct Capsule {
  Eigen::Vector3f a = Eigen::Vector3f::Zero();
  Eigen::Vector3f b = Eigen::Vector3f::Zero();
  float radius = 0.0f;
};

struct BodyShape {
  float stature = 1.75f;  ///< standing height [m]
  float build = 1.0f;     ///< girth scale of trunk and limbs (0.8 slim .. 1.3 heavy)
};

enum class Lying { kSupine, kProne, kSide };

/// Joint angles of a lying pose [deg]. Angles lie in the floor plane unless stated: limb angles
/// are measured from the direction of the feet, outward (arms, supine legs) or toward the
/// front of the body (side-lying legs and arms).
struct BodyPose {
  std::string name;
  Lying lying = Lying::kSupine;
  float trunk_bend = 0.0f;       ///< upper body turned about the waist toward the front
  float shoulder[2] = {10, 10};  ///< arm angle, right then left: 0 along the side, 180 up
  float elbow[2] = {0, 0};       ///< forearm bend inward
  float hip[2] = {3, 3};         ///< leg angle: abduction (supine/prone) or flexion (side)
  float knee[2] = {0, 0};        ///< shin bend back from the thigh
  float knee_lift = 0.0f;        ///< supine: thighs raised this far off the floor, feet down
};

/// The posed body in its own frame: the floor is z = 0 (z up), the body's long axis is +x
/// from the feet toward the head when straight, +y is its left (its front when on the side).
struct PosedBody {
  std::vector<Capsule> capsules;
  Eigen::Vector2f head = Eigen::Vector2f::Zero();  ///< centre of the head on the floor
  Eigen::Vector2f feet = Eigen::Vector2f::Zero();  ///< midpoint of the ankles on the floor
};

[[nodiscard]] PosedBody poseBody(const BodyShape& shape, const BodyPose& pose);

/// The named lying poses of the template bank and the simulator: supine straight, arms out,
/// arms above the head, spread, star (arms out, legs apart), knees up, legs together, one knee
/// bent out; prone straight and arms up; on the side, knees bent, recovery position, curled.
[[nodiscard]] const std::vector<BodyPose>& standardPoses();

/// The footprint of capsules on the floor z = 0 as seen from above: cells of `cell` metres on
/// [lo, hi), with the top surface height of each cell (0 outside the body).
struct Footprint {
  int cols = 0, rows = 0;
  float cell = 0.02f;
  Eigen::Vector2f lo = Eigen::Vector2f::Zero();  ///< corner of cell (0, 0)
  std::vector<float> height;                     ///< row-major, rows x cols
  [[nodiscard]] Eigen::Vector2f centroid() const;
  [[nodiscard]] int area() const;
  /// Empty (all 0) cells covering [lo, hi] with one cell of margin, aligned to multiples of
  /// `cell`: the canvas of rasterizeFootprint and of the simulator's meshes.
  [[nodiscard]] static Footprint covering(const Eigen::Vector2f& lo, const Eigen::Vector2f& hi, float cell);
};
[[nodiscard]] Footprint rasterizeFootprint(const std::vector<Capsule>& capsules, float cell);

}  // namespace gppc
