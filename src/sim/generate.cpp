#include "gppc/sim/generate.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "../rng.hpp"

namespace gppc::sim {

namespace {

constexpr float kDeg = static_cast<float>(M_PI) / 180.0f;

Plane floorInSensor(const Eigen::Isometry3f& T_world_sensor) {
  const Eigen::Isometry3f T_sensor_world = T_world_sensor.inverse();
  const Eigen::Vector3f n = T_sensor_world.linear() * Eigen::Vector3f::UnitZ();
  const Eigen::Vector3f p = T_sensor_world * Eigen::Vector3f::Zero();
  return Plane{n, -n.dot(p)};
}

/// A standard pose with every joint angle jittered by up to +-`jitter` degrees.
BodyPose jitteredPose(detail::Rng& rng, float jitter) {
  const auto& poses = standardPoses();
  BodyPose p = poses[rng.below(static_cast<std::uint32_t>(poses.size()))];
  const auto j = [&](float& a) { a += static_cast<float>(rng.uniform(-jitter, jitter)); };
  for (int i = 0; i < 2; ++i) j(p.shoulder[i]), j(p.elbow[i]), j(p.hip[i]), j(p.knee[i]);
  j(p.trunk_bend);
  for (int i = 0; i < 2; ++i) p.hip[i] = std::max(p.hip[i], 0.0f), p.knee[i] = std::max(p.knee[i], 0.0f);
  return p;
}

/// The person moved so that its footprint's centre lies at `where` (its body origin shifted
/// by the offset of that centre).
Person centredAt(Person person, const Eigen::Vector2f& where) {
  const PlacedBody placed = placeBody(person);
  person.position = where - (placed.center - person.position);
  return person;
}

Person randomPerson(detail::Rng& rng, Eigen::Vector2f where) {
  Person person;
  person.shape.stature = static_cast<float>(rng.uniform(1.5, 1.95));
  person.shape.build = static_cast<float>(rng.uniform(0.85, 1.25));
  person.pose = jitteredPose(rng, 10.0f);
  person.yaw = static_cast<float>(rng.uniform(0.0, 2.0 * M_PI));
  return centredAt(std::move(person), where);
}

/// The MakeHuman mesh laid supine or prone (layMesh: its arms keep the A-pose's angle).
Person meshPerson(detail::Rng& rng, Eigen::Vector2f where, std::shared_ptr<const HumanMesh> mesh) {
  Person person;
  person.mesh = std::move(mesh);
  person.shape.stature = static_cast<float>(rng.uniform(1.5, 1.95));
  person.shape.build = static_cast<float>(rng.uniform(0.85, 1.25));
  const bool prone = rng.chance(0.5);
  person.pose.lying = prone ? Lying::kProne : Lying::kSupine;
  person.pose.name = prone ? "makehuman_prone" : "makehuman_supine";
  person.yaw = static_cast<float>(rng.uniform(0.0, 2.0 * M_PI));
  return centredAt(std::move(person), where);
}

/// Floor point seen at pixel (u, v), or nothing when that ray does not reach the floor.
bool floorAtPixel(const CameraModel& cam, const Mount& mount, float u, float v,
                  Eigen::Vector2f& out) {
  const Eigen::Isometry3f T = cameraPose(mount);
  const Eigen::Vector3f d = T.linear() * Eigen::Vector3f((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0f);
  if (d.z() >= -1e-3f) return false;
  const float t = -T.translation().z() / d.z();
  out = (T.translation() + t * d).head<2>();
  return true;
}

float clearance(const Scene& scene, const Eigen::Vector2f& p) {
  float best = 1e9f;
  for (const auto& person : scene.people) {
    const PlacedBody body = placeBody(person);
    for (const auto& c : body.capsules)
      for (const auto& q : {c.a, c.b}) best = std::min(best, (q.head<2>() - p).norm() - c.radius);
    for (std::size_t i = 0; i < body.mesh.vertices.size(); i += 16)  // the mesh is dense
      best = std::min(best, (body.mesh.vertices[i].head<2>() - p).norm());
  }
  for (const auto& b : scene.boxes) best = std::min(best, (b.center.head<2>() - p).norm() - 0.5f * b.size.head<2>().norm());
  for (const auto& c : scene.objects) best = std::min(best, ((c.a + c.b).head<2>() / 2 - p).norm() - 0.5f * (c.b - c.a).norm());
  return best;
}

void addBox(Scene& s, Eigen::Vector2f xy, Eigen::Vector3f size, float yaw, float z0, std::string label) {
  s.boxes.push_back({Eigen::Vector3f(xy.x(), xy.y(), z0 + size.z() / 2), size, yaw});
  if (!label.empty()) s.labels.push_back(std::move(label));
}

/// Furniture and debris near `xy`: box, chair, table, debris.
void addClutter(Scene& s, detail::Rng& rng, Eigen::Vector2f xy) {
  const float yaw = static_cast<float>(rng.uniform(0, M_PI));
  const Eigen::Vector2f ex(std::cos(yaw), std::sin(yaw)), ey(-ex.y(), ex.x());
  switch (rng.below(4)) {
    case 0: {
      const Eigen::Vector3f size(rng.uniform(0.2, 0.6), rng.uniform(0.2, 0.6), rng.uniform(0.1, 0.6));
      addBox(s, xy, size, yaw, 0, "box");
      break;
    }
    case 1: {  // chair: four legs, a seat at 0.45 m, a back rest
      for (const float a : {-0.2f, 0.2f})
        for (const float b : {-0.2f, 0.2f}) addBox(s, xy + a * ex + b * ey, {0.04f, 0.04f, 0.45f}, yaw, 0, "");
      addBox(s, xy, {0.45f, 0.45f, 0.04f}, yaw, 0.45f, "chair");
      addBox(s, xy - 0.21f * ex, {0.04f, 0.45f, 0.45f}, yaw, 0.49f, "");
      break;
    }
    case 2: {  // table: legs and a top at 0.75 m
      for (const float a : {-0.5f, 0.5f})
        for (const float b : {-0.35f, 0.35f}) addBox(s, xy + a * ex + b * ey, {0.05f, 0.05f, 0.73f}, yaw, 0, "");
      addBox(s, xy, {1.1f, 0.8f, 0.03f}, yaw, 0.73f, "table");
      break;
    }
    default: {  // debris: a few small blocks
      const int n = 2 + static_cast<int>(rng.below(4));
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector2f off(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3));
        addBox(s, xy + off, Eigen::Vector3f(rng.uniform(0.05, 0.2), rng.uniform(0.05, 0.2), rng.uniform(0.04, 0.15)),
               static_cast<float>(rng.uniform(0, M_PI)), 0, i == 0 ? "debris" : "");
      }
    }
  }
}

/// Body-sized things that are not people: a long box, a rolled carpet, a bench.
void addDecoy(Scene& s, detail::Rng& rng, Eigen::Vector2f xy) {
  const float yaw = static_cast<float>(rng.uniform(0, M_PI));
  const Eigen::Vector2f ex(std::cos(yaw), std::sin(yaw)), ey(-ex.y(), ex.x());
  switch (rng.below(3)) {
    case 0: {
      const Eigen::Vector3f size(rng.uniform(1.5, 2.0), rng.uniform(0.3, 0.5), rng.uniform(0.15, 0.35));
      addBox(s, xy, size, yaw, 0, "long_box");
      break;
    }
    case 1: {
      const float r = static_cast<float>(rng.uniform(0.1, 0.18)), half = static_cast<float>(rng.uniform(0.75, 1.1));
      const Eigen::Vector2f a = xy - half * ex, b = xy + half * ex;
      s.objects.push_back({Eigen::Vector3f(a.x(), a.y(), r), Eigen::Vector3f(b.x(), b.y(), r), r});
      s.labels.push_back("rolled_carpet");
      break;
    }
    default: {
      const float len = static_cast<float>(rng.uniform(1.2, 1.8));
      addBox(s, xy, {len, 0.38f, 0.05f}, yaw, 0.42f, "bench");
      for (const float a : {-0.45f * len, 0.45f * len}) addBox(s, xy + a * ex, {0.05f, 0.36f, 0.42f}, yaw, 0, "");
    }
  }
}

/// A point on the floor in view of the camera, 1.0-3.2 m from it, or false.
bool pointInView(detail::Rng& rng, const CameraModel& cam, const Mount& mount, float margin,
                 Eigen::Vector2f& out) {
  for (int tries = 0; tries < 50; ++tries) {
    const float u = static_cast<float>(rng.uniform(margin, 1.0 - margin)) * cam.width;
    const float v = static_cast<float>(rng.uniform(0.25 + 0.5 * margin, 0.95 - 0.3 * margin)) * cam.height;
    if (!floorAtPixel(cam, mount, u, v, out)) continue;
    const float range = (Eigen::Vector3f(out.x(), out.y(), 0) - Eigen::Vector3f(mount.x, mount.y, mount.height)).norm();
    if (range > 1.0f && range < 3.2f) return true;
  }
  return false;
}

Sample finish(const std::string& protocol, int index, const Scene& scene, const Mount& mount,
              bool camera, const CameraModel& cam, const LidarModel& lidar, std::uint64_t seed) {
  Sample out;
  out.cloud = camera ? renderCamera(scene, cam, mount, seed) : renderLidar(scene, lidar, mount, seed);
  SceneTruth& t = out.truth;
  t.protocol = protocol;
  t.index = index;
  t.sensor = camera ? "xtion" : fmt::format("lidar{}", lidar.elevations_deg.size());
  t.floor = floorInSensor(out.cloud.T_world_sensor);
  t.height = mount.height, t.pitch_deg = mount.pitch_deg, t.roll_deg = mount.roll_deg;
  for (int k = 0; k < static_cast<int>(scene.people.size()); ++k)
    t.people.push_back(personTruth(scene, k, out.cloud, camera, cam, lidar));
  t.clutter = scene.labels;
  return out;
}

}  // namespace

PersonTruth personTruth(const Scene& scene, int person, const Rendering& cloud, bool camera,
                        const CameraModel& cam, const LidarModel& lidar) {
  const Person& p = scene.people.at(person);
  const PlacedBody placed = placeBody(p);
  const Eigen::Isometry3f T_sw = cloud.T_world_sensor.inverse();
  const auto toSensor = [&](const Eigen::Vector2f& xy) -> Point3f {
    return T_sw * Eigen::Vector3f(xy.x(), xy.y(), 0.0f);
  };
  PersonTruth t;
  t.center = toSensor(placed.center);
  t.head = toSensor(placed.head);
  t.feet = toSensor(placed.feet);
  t.length = placed.length, t.width = placed.width;
  t.pose = p.pose.name;
  t.stature = p.shape.stature;

  // Visibility: rays from the sensor to points of the body's upper surface.
  const Footprint fp = footprintOf(placed, 0.04f);
  const Eigen::Vector3f origin = cloud.T_world_sensor.translation();
  float lo_el = 0, hi_el = 0;
  if (!camera && !lidar.elevations_deg.empty()) {
    lo_el = *std::min_element(lidar.elevations_deg.begin(), lidar.elevations_deg.end());
    hi_el = *std::max_element(lidar.elevations_deg.begin(), lidar.elevations_deg.end());
  }
  const SceneRaycaster rays(scene);
  int total = 0, seen = 0;
  for (int r = 0; r < fp.rows; ++r)
    for (int c = 0; c < fp.cols; ++c) {
      const float h = fp.height[static_cast<std::size_t>(r) * fp.cols + c];
      if (h <= 0.0f) continue;
      ++total;
      const Eigen::Vector3f w(fp.lo.x() + (c + 0.5f) * fp.cell, fp.lo.y() + (r + 0.5f) * fp.cell, h - 0.005f);
      const Eigen::Vector3f s = T_sw * w;
      const float range = s.norm();
      if (camera) {
        if (s.z() < cam.min_range || s.z() > cam.max_range) continue;
        const float u = cam.fx * s.x() / s.z() + cam.cx, v = cam.fy * s.y() / s.z() + cam.cy;
        if (u < 0 || v < 0 || u >= cam.width || v >= cam.height) continue;
      } else {
        const float el = std::asin(s.z() / range) / kDeg;
        if (el < lo_el - 0.5f || el > hi_el + 0.5f || range > lidar.max_range) continue;
      }
      int who = -1;
      const Eigen::Vector3f dir = (w - origin).normalized();
      const float hit = rays.cast(origin, dir, &who);
      if (who == person && hit > range - 0.05f) ++seen;
    }
  t.visible = total ? static_cast<float>(seen) / total : 0.0f;
  return t;
}

const std::vector<std::string>& protocolNames() {
  static const std::vector<std::string> names = {"paper16", "random", "negatives", "lidar", "makehuman",
                                                  "makehuman_lidar"};
  return names;
}

Sample generateScene(const std::string& protocol, int index, std::uint64_t seed, const Assets& assets) {
  const bool mesh_people = protocol == "makehuman" || protocol == "makehuman_lidar";
  if (mesh_people && !assets.human_mesh)
    throw InvalidArgument(fmt::format("protocol {} needs the MakeHuman base mesh (Assets::human_mesh)", protocol));
  detail::Rng rng(seed * 1000003ull + static_cast<std::uint64_t>(index) * 7919ull +
                  std::hash<std::string>{}(protocol) % 100003ull);
  const CameraModel cam;
  Scene scene;
  Mount mount;
  if (protocol == "paper16") {
    // The paper's experiment: 4 camera angles x 4 body positions and headings, one straight
    // supine body (a dummy of 1.75 m), no clutter.
    if (index < 0 || index >= 16) throw InvalidArgument(fmt::format("paper16 has scenes 0..15, not {}", index));
    const float pitches[4] = {20.0f, 30.0f, 40.0f, 50.0f};
    const float headings[4] = {0.0f, 50.0f, 95.0f, 140.0f};
    const float lateral[4] = {0.0f, 0.25f, -0.2f, 0.1f};
    mount.height = 1.0f;
    mount.pitch_deg = pitches[index / 4];
    Eigen::Vector2f centre;
    (void)floorAtPixel(cam, mount, cam.cx, cam.cy + 0.1f * cam.height, centre);
    centre.x() = std::clamp(centre.x(), 1.2f, 2.6f);
    centre.y() += lateral[index % 4];
    Person person;
    person.pose = standardPoses().front();
    person.yaw = headings[index % 4] * kDeg;
    scene.people.push_back(centredAt(std::move(person), centre));
    return finish(protocol, index, scene, mount, true, cam, {}, seed);
  }
  if (protocol == "random" || protocol == "negatives" || protocol == "makehuman") {
    // Mounts that see at least a body length of floor (a low camera pitched steeply sees
    // under a metre of it, and nobody fits in view).
    mount.height = static_cast<float>(rng.uniform(0.6, 1.5));
    mount.pitch_deg = static_cast<float>(rng.uniform(15.0, 50.0));
    mount.roll_deg = static_cast<float>(rng.uniform(-4.0, 4.0));
    Eigen::Vector2f where;
    if (protocol != "negatives") {
      const int people = rng.chance(0.2) ? 2 : 1;
      for (int k = 0; k < 50 && static_cast<int>(scene.people.size()) < people; ++k) {
        if (!pointInView(rng, cam, mount, 0.3f, where)) continue;
        if (!scene.people.empty() && clearance(scene, where) < 0.45f) continue;
        scene.people.push_back(mesh_people ? meshPerson(rng, where, assets.human_mesh) : randomPerson(rng, where));
      }
    } else {
      const int decoys = 1 + static_cast<int>(rng.below(2));
      for (int k = 0; k < decoys; ++k)
        if (pointInView(rng, cam, mount, 0.1f, where) && clearance(scene, where) > 1.2f) addDecoy(scene, rng, where);
    }
    const int clutter = static_cast<int>(rng.below(4));
    for (int k = 0; k < clutter; ++k)
      if (pointInView(rng, cam, mount, 0.0f, where) && clearance(scene, where) > 0.6f) addClutter(scene, rng, where);
    if (rng.chance(0.3)) {  // a wall across the back of the view
      const float d = static_cast<float>(rng.uniform(2.5, 3.5));
      addBox(scene, Eigen::Vector2f(d, static_cast<float>(rng.uniform(-0.5, 0.5))), {0.1f, 6.0f, 2.5f},
             static_cast<float>(rng.uniform(-0.3, 0.3)), 0, "wall");
    }
    return finish(protocol, index, scene, mount, true, cam, {}, seed);
  }
  if (protocol == "lidar" || protocol == "makehuman_lidar") {
    static const LidarModel models[3] = {LidarModel::uniform(32, -22.5f, 22.5f, 0.2f), LidarModel::os1_64(),
                                         LidarModel::uniform(128, -22.5f, 22.5f, 0.35f)};
    const LidarModel& lidar = models[rng.below(3)];
    mount.height = static_cast<float>(rng.uniform(0.5, 1.2));
    mount.pitch_deg = static_cast<float>(rng.uniform(-2.0, 8.0));
    mount.roll_deg = static_cast<float>(rng.uniform(-3.0, 3.0));
    const auto around = [&](float lo, float hi) {
      const float r = static_cast<float>(rng.uniform(lo, hi)), a = static_cast<float>(rng.uniform(-M_PI, M_PI));
      return Eigen::Vector2f(r * std::cos(a), r * std::sin(a));
    };
    const int people = rng.chance(0.2) ? 2 : 1;
    for (int k = 0; k < 50 && static_cast<int>(scene.people.size()) < people; ++k) {
      const Eigen::Vector2f where = around(2.0f, 10.0f);
      if (!scene.people.empty() && clearance(scene, where) < 0.45f) continue;
      scene.people.push_back(mesh_people ? meshPerson(rng, where, assets.human_mesh) : randomPerson(rng, where));
    }
    const int clutter = static_cast<int>(rng.below(5));
    for (int k = 0; k < clutter; ++k) {
      const Eigen::Vector2f where = around(1.5f, 10.0f);
      if (clearance(scene, where) > 0.6f) addClutter(scene, rng, where);
    }
    return finish(protocol, index, scene, mount, false, cam, lidar, seed);
  }
  throw InvalidArgument(fmt::format("unknown protocol '{}' (paper16, random, negatives, lidar, makehuman, makehuman_lidar)", protocol));
}

}  // namespace gppc::sim
