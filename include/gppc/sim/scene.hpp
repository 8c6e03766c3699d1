// Scene simulator: floors with people lying on them and clutter, rendered by RGB-D cameras and
// spinning LiDARs, with ground truth. World frame: the floor is z = 0, z up, metres.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "gppc/body_model.hpp"
#include "gppc/sim/mesh.hpp"
#include "gppc/types.hpp"

namespace gppc::sim {

/// A box standing on the floor, turned by `yaw` about z.
struct Box {
  Eigen::Vector3f center = Eigen::Vector3f::Zero();  ///< world, z = half its height
  Eigen::Vector3f size = Eigen::Vector3f::Ones();    ///< full extents [m]
  float yaw = 0.0f;                                  ///< [rad]
};

struct Person {
  BodyShape shape;
  BodyPose pose;
  /// When set, the body is this standing mesh laid down by layMesh (pose.lying; the joint
  /// angles do not apply) instead of the articulated capsules of poseBody.
  std::shared_ptr<const HumanMesh> mesh;
  Eigen::Vector2f position = Eigen::Vector2f::Zero();  ///< world xy of the body frame origin
  float yaw = 0.0f;                                    ///< body +x (toward head) from world x [rad]
};

/// Everything in a scene, in the world frame.
struct Scene {
  std::vector<Person> people;
  std::vector<Box> boxes;            ///< furniture, walls, debris, long boxes
  std::vector<Capsule> objects;      ///< rolled carpets, pipes, logs (capsules on the floor)
  std::vector<std::string> labels;   ///< what the non-people things are, for reports
};

/// A person's body in world coordinates: capsules (or a mesh) and floor points of head, feet,
/// centroid.
struct PlacedBody {
  std::vector<Capsule> capsules;
  TriangleMesh mesh;  ///< the body when the person has a mesh; capsules are empty then
  Eigen::Vector2f head, feet, center;
  float length = 0.0f, width = 0.0f;
};
[[nodiscard]] PlacedBody placeBody(const Person& person);
/// The placed body seen from above (rasterizeFootprint or rasterizeMesh).
[[nodiscard]] Footprint footprintOf(const PlacedBody& body, float cell);

/// Where the sensor is: its origin at (x, y, height), turned by yaw about the world z, pitched
/// down by pitch and rolled by roll [deg].
struct Mount {
  float x = 0.0f, y = 0.0f, height = 0.8f;
  float yaw_deg = 0.0f, pitch_deg = 30.0f, roll_deg = 0.0f;
};

/// Structured-light RGB-D camera, by default the paper's ASUS Xtion (640x480, 58 x 45 deg).
/// Points are in its optical frame: x right, y down, z forward.
struct CameraModel {
  int width = 640, height = 480;
  float fx = 577.3f, fy = 579.4f;  ///< 58 deg and 45 deg fields of view
  float cx = 319.5f, cy = 239.5f;
  float min_range = 0.8f, max_range = 3.5f;  ///< depth limits [m]
  /// Axial noise sigma(z) = noise_a + noise_b (z - 0.4)^2 [m] (Nguyen et al. 2012, Kinect).
  float noise_a = 0.0012f, noise_b = 0.0019f;
  float baseline = 0.075f;           ///< projector-camera baseline for disparity steps [m]
  float disparity_step = 0.125f;     ///< disparity quantisation [px]
  float dropout = 0.01f;             ///< share of pixels lost at random
  float edge_dropout = 0.5f;         ///< chance to lose a pixel at a depth edge
};

/// Spinning multi-beam LiDAR; points in its frame: x forward, y left, z up.
struct LidarModel {
  std::vector<float> elevations_deg;  ///< one per beam
  float azimuth_step_deg = 0.2f;
  float min_range = 0.3f, max_range = 60.0f;
  float range_noise = 0.015f;  ///< sigma [m]
  float dropout = 0.02f;
  /// Beams spread evenly over [lo, hi] degrees.
  [[nodiscard]] static LidarModel uniform(int beams, float lo, float hi, float azimuth_step);
  [[nodiscard]] static LidarModel vlp16();   ///< 16 beams, -15..15 deg, 0.2 deg
  [[nodiscard]] static LidarModel os1_64();  ///< 64 beams, -16.6..16.6 deg, 0.35 deg
};

/// A rendered cloud with the sensor pose it was rendered from.
struct Rendering {
  std::vector<Point3f> points;  ///< sensor frame; NaN where an organized pixel has no return
  int width = 0, height = 0;    ///< organized size; 0 for LiDAR
  Eigen::Isometry3f T_world_sensor = Eigen::Isometry3f::Identity();
  std::vector<int> hit_person;  ///< per point: index of the person it hit, -1 otherwise
  /// Per point of a LiDAR rendering, its beam numbered from the lowest elevation up, as a
  /// Velodyne or Ouster driver's `ring` field numbers them; empty for a camera.
  std::vector<std::uint16_t> rings;
};

[[nodiscard]] Eigen::Isometry3f cameraPose(const Mount& mount);  ///< optical frame in world
[[nodiscard]] Eigen::Isometry3f lidarPose(const Mount& mount);   ///< LiDAR frame in world

[[nodiscard]] Rendering renderCamera(const Scene& scene, const CameraModel& camera,
                                     const Mount& mount, std::uint64_t seed);
[[nodiscard]] Rendering renderLidar(const Scene& scene, const LidarModel& lidar,
                                    const Mount& mount, std::uint64_t seed);

/// Nearest hits along world rays among the scene's people, things and the floor z = 0, with
/// the bodies placed once for many rays.
class SceneRaycaster {
 public:
  explicit SceneRaycaster(const Scene& scene);
  ~SceneRaycaster();
  /// Distance along the unit direction to the nearest hit, or infinity when nothing is hit.
  /// `person` receives the index of a hit person or -1.
  [[nodiscard]] float cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir,
                           int* person = nullptr) const;

 private:
  struct Impl;
  std::unique_ptr<const Impl> impl_;
};

}  // namespace gppc::sim
