#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "../rng.hpp"
#include "gppc/sim/scene.hpp"
#include "gppc/template_bank.hpp"

namespace gppc::sim {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kDeg = static_cast<float>(M_PI) / 180.0f;

/// Ray-capsule intersection (nearest t > 0), after Inigo Quilez's closed form.
float hitCapsule(const Eigen::Vector3f& ro, const Eigen::Vector3f& rd, const Capsule& c) {
  const Eigen::Vector3f ba = c.b - c.a, oa = ro - c.a;
  const float baba = ba.dot(ba), bard = ba.dot(rd), baoa = ba.dot(oa);
  const float rdoa = rd.dot(oa), oaoa = oa.dot(oa);
  const float r2 = c.radius * c.radius;
  float a = baba - bard * bard;
  float b = baba * rdoa - baoa * bard;
  float cc = baba * oaoa - baoa * baoa - r2 * baba;
  if (baba > 1e-12f && std::abs(a) > 1e-12f) {
    const float h = b * b - a * cc;
    if (h >= 0.0f) {
      const float t = (-b - std::sqrt(h)) / a;
      const float y = baoa + t * bard;
      if (y > 0.0f && y < baba && t > 0.0f) return t;
    }
  }
  // The caps: spheres at a and b.
  float best = kInf;
  for (const Eigen::Vector3f& centre : {c.a, c.b}) {
    const Eigen::Vector3f oc = ro - centre;
    const float bb = oc.dot(rd), c2 = oc.dot(oc) - r2, h = bb * bb - c2;
    if (h < 0.0f) continue;
    const float t = -bb - std::sqrt(h);
    if (t > 0.0f) best = std::min(best, t);
  }
  return best;
}

float hitBox(const Eigen::Vector3f& ro, const Eigen::Vector3f& rd, const Box& box) {
  const float c = std::cos(-box.yaw), s = std::sin(-box.yaw);
  const Eigen::Vector3f o = ro - box.center;
  const Eigen::Vector3f lo(c * o.x() - s * o.y(), s * o.x() + c * o.y(), o.z());
  const Eigen::Vector3f ld(c * rd.x() - s * rd.y(), s * rd.x() + c * rd.y(), rd.z());
  float t0 = 0.0f, t1 = kInf;
  for (int i = 0; i < 3; ++i) {
    const float half = 0.5f * box.size(i);
    if (std::abs(ld(i)) < 1e-9f) {
      if (std::abs(lo(i)) > half) return kInf;
      continue;
    }
    float a = (-half - lo(i)) / ld(i), b = (half - lo(i)) / ld(i);
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return kInf;
  }
  return t0 > 0.0f ? t0 : kInf;
}

/// Bounding sphere of a person's capsules, to skip most of them per ray.
struct Bound {
  Eigen::Vector3f centre;
  float radius;
};

Bound boundOf(const PlacedBody& body) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(kInf), hi = -lo;
  for (const auto& c : body.capsules) {
    lo = lo.cwiseMin(c.a.cwiseMin(c.b) - Eigen::Vector3f::Constant(c.radius));
    hi = hi.cwiseMax(c.a.cwiseMax(c.b) + Eigen::Vector3f::Constant(c.radius));
  }
  for (const auto& v : body.mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  return {(lo + hi) / 2, (hi - lo).norm() / 2};
}

bool missesSphere(const Eigen::Vector3f& ro, const Eigen::Vector3f& rd, const Bound& s) {
  const Eigen::Vector3f oc = ro - s.centre;
  const float b = oc.dot(rd), c = oc.dot(oc) - s.radius * s.radius;
  return c > 0.0f && (b > 0.0f || b * b - c < 0.0f);
}

Eigen::Matrix3f mountRotation(const Mount& m, const Eigen::Matrix3f& level) {
  const Eigen::Matrix3f R = (Eigen::AngleAxisf(m.yaw_deg * kDeg, Eigen::Vector3f::UnitZ()) *
                             Eigen::AngleAxisf(m.pitch_deg * kDeg, Eigen::Vector3f::UnitY()) *
                             Eigen::AngleAxisf(m.roll_deg * kDeg, Eigen::Vector3f::UnitX()))
                                .toRotationMatrix();
  return R * level;
}

}  // namespace

PlacedBody placeBody(const Person& person) {
  PlacedBody out;
  Eigen::Vector2f head, feet, centroid;
  if (person.mesh) {
    LaidMesh laid = layMesh(*person.mesh, person.shape, person.pose.lying);
    const BodyTemplate t = makeTemplate(rasterizeMesh(laid.mesh, 0.01f), laid.head, laid.feet, person.pose.name);
    out.mesh = std::move(laid.mesh);
    head = laid.head, feet = laid.feet, centroid = laid.head - t.head;
    out.length = t.length, out.width = t.width;
  } else {
    const PosedBody posed = poseBody(person.shape, person.pose);
    const BodyTemplate t = makeTemplate(posed, 0.01f, person.pose.name);
    out.capsules = posed.capsules;
    // The template is centred on the footprint's centroid: its head point is head - centroid.
    head = posed.head, feet = posed.feet, centroid = posed.head - t.head;
    out.length = t.length, out.width = t.width;
  }
  const Eigen::Matrix2f R = Eigen::Rotation2Df(person.yaw).toRotationMatrix();
  const auto toWorld2 = [&](const Eigen::Vector2f& p) -> Eigen::Vector2f {
    return person.position + R * p;
  };
  for (Capsule& c : out.capsules) {
    c.a.head<2>() = toWorld2(c.a.head<2>());
    c.b.head<2>() = toWorld2(c.b.head<2>());
  }
  for (Eigen::Vector3f& v : out.mesh.vertices) v.head<2>() = toWorld2(v.head<2>());
  out.center = toWorld2(centroid);
  out.head = toWorld2(head);
  out.feet = toWorld2(feet);
  return out;
}

Footprint footprintOf(const PlacedBody& body, float cell) {
  return body.mesh.vertices.empty() ? rasterizeFootprint(body.capsules, cell) : rasterizeMesh(body.mesh, cell);
}

Eigen::Isometry3f cameraPose(const Mount& mount) {
  Eigen::Matrix3f level;  // optical axes of a camera looking along world +x, level
  level.col(0) = Eigen::Vector3f(0, -1, 0);
  level.col(1) = Eigen::Vector3f(0, 0, -1);
  level.col(2) = Eigen::Vector3f(1, 0, 0);
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  T.linear() = mountRotation(mount, level);
  T.translation() = Eigen::Vector3f(mount.x, mount.y, mount.height);
  return T;
}

Eigen::Isometry3f lidarPose(const Mount& mount) {
  Eigen::Isometry3f T = Eigen::Isometry3f::Identity();
  T.linear() = mountRotation(mount, Eigen::Matrix3f::Identity());
  T.translation() = Eigen::Vector3f(mount.x, mount.y, mount.height);
  return T;
}

struct SceneRaycaster::Impl {
  const Scene& scene;
  std::vector<std::vector<Capsule>> bodies;
  std::vector<std::unique_ptr<MeshRaycaster>> meshes;  ///< null for capsule bodies
  std::vector<Bound> bounds;

  explicit Impl(const Scene& s) : scene(s) {
    for (const auto& p : s.people) {
      const PlacedBody placed = placeBody(p);
      bodies.push_back(placed.capsules);
      meshes.push_back(placed.mesh.triangles.empty() ? nullptr : std::make_unique<MeshRaycaster>(placed.mesh));
      bounds.push_back(boundOf(placed));
    }
  }

  float cast(const Eigen::Vector3f& ro, const Eigen::Vector3f& rd, int* person) const {
    float best = kInf;
    int who = -1;
    if (rd.z() < 0.0f) best = -ro.z() / rd.z();  // the floor z = 0
    for (std::size_t k = 0; k < bodies.size(); ++k) {
      if (missesSphere(ro, rd, bounds[k])) continue;
      if (meshes[k]) {
        const float t = meshes[k]->cast(ro, rd);
        if (t < best) best = t, who = static_cast<int>(k);
      }
      for (const auto& c : bodies[k]) {
        const float t = hitCapsule(ro, rd, c);
        if (t < best) best = t, who = static_cast<int>(k);
      }
    }
    for (const auto& c : scene.objects) {
      const float t = hitCapsule(ro, rd, c);
      if (t < best) best = t, who = -1;
    }
    for (const auto& b : scene.boxes) {
      const float t = hitBox(ro, rd, b);
      if (t < best) best = t, who = -1;
    }
    if (person) *person = who;
    return best;
  }
};

SceneRaycaster::SceneRaycaster(const Scene& scene) : impl_(std::make_unique<const Impl>(scene)) {}
SceneRaycaster::~SceneRaycaster() = default;

float SceneRaycaster::cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, int* person) const {
  return impl_->cast(origin, dir, person);
}

Rendering renderCamera(const Scene& scene, const CameraModel& cam, const Mount& mount,
                       std::uint64_t seed) {
  const SceneRaycaster rays(scene);
  Rendering out;
  out.width = cam.width;
  out.height = cam.height;
  out.T_world_sensor = cameraPose(mount);
  const Eigen::Matrix3f R = out.T_world_sensor.linear();
  const Eigen::Vector3f origin = out.T_world_sensor.translation();
  const std::size_t n = static_cast<std::size_t>(cam.width) * cam.height;
  std::vector<float> depth(n, kInf);
  out.hit_person.assign(n, -1);
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3f ray((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0f);
      const float len = ray.norm();
      const std::size_t i = static_cast<std::size_t>(v) * cam.width + u;
      const float t = rays.cast(origin, R * (ray / len), &out.hit_person[i]);
      depth[i] = t / len;  // z of the hit in the optical frame
    }
  detail::Rng rng(seed);
  out.points.assign(n, Point3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  const float fb = cam.fx * cam.baseline;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * cam.width + u;
      const float z = depth[i];
      const bool lost = rng.chance(cam.dropout);
      if (!std::isfinite(z) || z < cam.min_range || z > cam.max_range || lost) continue;
      // Structured light fails where the depth jumps: the projector's pattern is shadowed.
      bool edge = false;
      for (const auto& [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const int uu = u + du, vv = v + dv;
        if (uu < 0 || vv < 0 || uu >= cam.width || vv >= cam.height) continue;
        edge |= std::abs(depth[static_cast<std::size_t>(vv) * cam.width + uu] - z) > 0.04f * z;
      }
      if (edge && rng.chance(cam.edge_dropout)) continue;
      const float sigma = cam.noise_a + cam.noise_b * (z - 0.4f) * (z - 0.4f);
      float zn = z + sigma * static_cast<float>(rng.normal());
      // Disparity is measured in steps of disparity_step pixels: depth comes in steps that
      // grow with z^2.
      const float disparity = std::round(fb / zn / cam.disparity_step) * cam.disparity_step;
      if (disparity <= 0.0f) continue;
      zn = fb / disparity;
      out.points[i] = Point3f((u - cam.cx) / cam.fx * zn, (v - cam.cy) / cam.fy * zn, zn);
    }
  for (std::size_t i = 0; i < n; ++i)
    if (!isFinite(out.points[i])) out.hit_person[i] = -1;
  return out;
}

LidarModel LidarModel::uniform(int beams, float lo, float hi, float azimuth_step) {
  LidarModel m;
  for (int b = 0; b < beams; ++b)
    m.elevations_deg.push_back(beams == 1 ? lo : lo + (hi - lo) * b / (beams - 1));
  m.azimuth_step_deg = azimuth_step;
  return m;
}
LidarModel LidarModel::vlp16() { return uniform(16, -15.0f, 15.0f, 0.2f); }
LidarModel LidarModel::os1_64() { return uniform(64, -16.6f, 16.6f, 0.35f); }

Rendering renderLidar(const Scene& scene, const LidarModel& lidar, const Mount& mount,
                      std::uint64_t seed) {
  const SceneRaycaster rays(scene);
  Rendering out;
  out.T_world_sensor = lidarPose(mount);
  const Eigen::Matrix3f R = out.T_world_sensor.linear();
  const Eigen::Vector3f origin = out.T_world_sensor.translation();
  detail::Rng rng(seed);
  const int steps = static_cast<int>(std::lround(360.0f / lidar.azimuth_step_deg));
  // Beam b's ring number: its rank by elevation (the model may list its beams in any order).
  const std::vector<float>& el_deg = lidar.elevations_deg;
  for (std::size_t b = 0; b < el_deg.size(); ++b) {
    std::size_t below = 0;  // beams lower, or as low and listed first
    for (std::size_t o = 0; o < el_deg.size(); ++o) below += el_deg[o] < el_deg[b] || (el_deg[o] == el_deg[b] && o < b);
    const auto ring = static_cast<std::uint16_t>(below);
    const float elevation = el_deg[b];
    for (int k = 0; k < steps; ++k) {
      const float az = k * lidar.azimuth_step_deg * kDeg, el = elevation * kDeg;
      const Eigen::Vector3f dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                std::sin(el));
      int who = -1;
      const float t = rays.cast(origin, R * dir, &who);
      if (rng.chance(lidar.dropout) || !std::isfinite(t)) continue;
      const float r = t + lidar.range_noise * static_cast<float>(rng.normal());
      if (r < lidar.min_range || r > lidar.max_range) continue;
      out.points.push_back(r * dir);
      out.hit_person.push_back(who);
      out.rings.push_back(ring);
    }
  }
  return out;
}

}  // namespace gppc::sim
