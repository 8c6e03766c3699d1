// Scene protocols with ground truth: paper16, random, negatives, lidar.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gppc/sim/scene.hpp"

namespace gppc::sim {

/// One person's ground truth, in the sensor frame, with the meaning of `gppc detect`'s fields:
/// centre (footprint centroid), head and feet points on the floor, footprint size [m].
struct PersonTruth {
  Point3f center, head, feet;
  float length = 0.0f, width = 0.0f;
  std::string pose;
  float stature = 0.0f;
  float visible = 0.0f;  ///< share of the body's upper surface in view and not hidden [0..1]
};

struct SceneTruth {
  std::string protocol;
  int index = 0;
  std::string sensor;  ///< "xtion" or "lidarN" (N beams)
  Plane floor;         ///< in the sensor frame, normal toward the sensor
  float height = 0.0f, pitch_deg = 0.0f, roll_deg = 0.0f;
  std::vector<PersonTruth> people;
  std::vector<std::string> clutter;  ///< labels of the other things in the scene
};

struct Sample {
  Rendering cloud;
  SceneTruth truth;
};

/// What some protocols render besides the built-in models.
struct Assets {
  /// `makehuman`: a standing human mesh (loadMakeHuman of MakeHuman's base.obj).
  std::shared_ptr<const HumanMesh> human_mesh;
};

/// The protocols `gppc sim` knows. `makehuman` is `random` (and `makehuman_lidar` is `lidar`)
/// with the people drawn as the MakeHuman mesh (supine or prone, statures 1.5-1.95 m, builds
/// 0.85-1.25) instead of the articulated body the templates are made from.
[[nodiscard]] const std::vector<std::string>& protocolNames();
/// Scene `index` of a protocol, deterministic for (protocol, index, seed, assets). Throws
/// InvalidArgument for an unknown protocol or a missing asset; paper16 has indices 0..15 only.
[[nodiscard]] Sample generateScene(const std::string& protocol, int index, std::uint64_t seed,
                                   const Assets& assets = {});

/// Ground truth of a person in a rendered scene (visibility by casting rays to the body).
[[nodiscard]] PersonTruth personTruth(const Scene& scene, int person, const Rendering& cloud,
                                      bool camera, const CameraModel& cam,
                                      const LidarModel& lidar);

}  // namespace gppc::sim
