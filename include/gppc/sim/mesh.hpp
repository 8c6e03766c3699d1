// Triangle meshes for the simulator: a human body that is not the articulated capsule model
// the templates are made from (the CC0 MakeHuman base mesh), so that accuracy can be measured
// on a body shape the detector was not built from.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "gppc/body_model.hpp"

namespace gppc::sim {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;  ///< vertex indices, counter-clockwise or not
};

/// The faces of one `g` group of a Wavefront OBJ file (polygons split into fans), with only
/// the vertices they use, multiplied by `scale` (MakeHuman's units are decimetres: 0.1).
/// An empty group name takes every face. Throws std::runtime_error naming the file and line
/// for a malformed line, and when the group has no faces.
[[nodiscard]] TriangleMesh loadObjGroup(const std::string& path, const std::string& group,
                                        float scale);

/// A standing human mesh: its skin (y up, facing +z, metres) and the joints layMesh bends.
struct HumanMesh {
  TriangleMesh skin;
  /// Joint centres, [0] on the -x side, [1] on the +x side.
  Eigen::Vector3f ankle[2], shoulder[2], hand[2];
};
/// MakeHuman's base mesh (hm08 `base.obj`): the `body` group in metres, the joints at the
/// centroids of its `joint-{r,l}-{ankle,shoulder,hand}` marker groups. Throws as loadObjGroup.
[[nodiscard]] HumanMesh loadMakeHuman(const std::string& obj_path);

/// A standing human mesh laid on the floor z = 0 in the body frame of PosedBody (+x from the
/// feet toward the head, z up): supine on its back or prone on its front (InvalidArgument for
/// on the side, where the A-pose's upper arm would stand up). Two joints bend, because a
/// rigidly laid standing mesh rests on its toes or its hands: the feet turn down at the
/// ankles (plantar flexion: 40 deg supine, 75 deg prone), and the arms turn at the shoulders
/// into the body's frontal plane (MakeHuman's A-pose holds the hands 0.3 m in front of the
/// hips), keeping their angle from the trunk. The mesh is scaled to `shape.stature` along its
/// height and by `shape.build` across it, and lies on the floor: prone, it is first pitched as
/// a rigid body comes to rest, until its centre is lowest (chest and knees down); then, as a
/// lying body is not rigid, each slice across its long axis sinks until its trunk or legs
/// touch the floor (a rigidly laid supine mesh rests on its buttocks with heels and head
/// 8-9 cm up, and a low LiDAR sees the floor under its legs). `head` is the centroid of the
/// top eighth of the body, `feet` that of its lowest 6 %, both on the floor.
struct LaidMesh {
  TriangleMesh mesh;
  Eigen::Vector2f head = Eigen::Vector2f::Zero();
  Eigen::Vector2f feet = Eigen::Vector2f::Zero();
};
[[nodiscard]] LaidMesh layMesh(const HumanMesh& standing, const BodyShape& shape, Lying lying);

/// The mesh seen from above: each cell of `cell` metres holds the height of the highest
/// triangle over its centre (0 where there is none), as rasterizeFootprint does for capsules;
/// the top surface, as a ray from above would meet it.
[[nodiscard]] Footprint rasterizeMesh(const TriangleMesh& mesh, float cell);

/// Nearest ray hits on a mesh through a bounding-volume hierarchy (median splits).
class MeshRaycaster {
 public:
  explicit MeshRaycaster(const TriangleMesh& mesh);
  /// Distance along the unit ray to the nearest triangle, or infinity.
  [[nodiscard]] float cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir) const;
  /// The same by testing every triangle: the oracle of the tests.
  [[nodiscard]] float castBruteForce(const Eigen::Vector3f& origin,
                                     const Eigen::Vector3f& dir) const;

 private:
  struct Node {
    Eigen::Vector3f lo, hi;
    int first = 0, count = 0;  ///< leaf: triangles [first, first + count); inner: count = 0
    int right = 0;             ///< inner: the right child (the left one follows the node)
  };
  int build(int first, int count);
  std::vector<Eigen::Vector3f> a_, e1_, e2_;  ///< per triangle: a corner and two edges
  std::vector<Node> nodes_;
};

}  // namespace gppc::sim
