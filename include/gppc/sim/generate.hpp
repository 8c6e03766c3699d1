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

/// The protocols `gppc sim` knows.
[[nodiscard]] const std::vector<std::string>& protocolNames();
/// Scene `index` of a protocol, deterministic for (protocol, index, seed). Throws
/// InvalidArgument for an unknown protocol; paper16 has indices 0..15 only.
[[nodiscard]] Sample generateScene(const std::string& protocol, int index, std::uint64_t seed);

/// Ground truth of a person in a rendered scene (visibility by casting rays to the body).
[[nodiscard]] PersonTruth personTruth(const Scene& scene, int person, const Rendering& cloud,
                                      bool camera, const CameraModel& cam,
                                      const LidarModel& lidar);

}  // namespace gppc::sim
