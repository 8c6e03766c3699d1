#include "gppc/sim/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <Eigen/Geometry>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

namespace gppc::sim {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

/// The vertex index of one `f` token ("7", "7/3", "7//2", "7/3/2"; negative counts back),
/// zero-based, or -1 when it is not a number.
long objIndex(const std::string& token, long vertices_so_far) {
  const std::string head = token.substr(0, token.find('/'));
  std::size_t used = 0;
  long i = 0;
  try {
    i = std::stol(head, &used);
  } catch (const std::exception&) {
    return -1;
  }
  if (used != head.size() || i == 0) return -1;
  return i > 0 ? i - 1 : vertices_so_far + i;
}

}  // namespace

TriangleMesh loadObjGroup(const std::string& path, const std::string& group, float scale) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open", path));
  std::vector<Eigen::Vector3f> all;
  std::vector<Eigen::Vector3i> faces;
  std::vector<int> face_line;
  bool in_group = group.empty();
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    std::istringstream ls(line);
    std::string key;
    if (!(ls >> key) || key[0] == '#') continue;
    const auto fail = [&](const std::string& why) {
      return std::runtime_error(fmt::format("{}:{}: {}", path, number, why));
    };
    if (key == "v") {
      Eigen::Vector3f v;
      if (!(ls >> v.x() >> v.y() >> v.z()) || !v.allFinite()) throw fail("a vertex needs three numbers");
      all.push_back(v * scale);
    } else if (key == "g") {
      std::string name;
      in_group = group.empty();
      while (ls >> name) in_group |= name == group;
    } else if (key == "f" && in_group) {
      std::vector<long> corners;
      for (std::string token; ls >> token;) {
        const long i = objIndex(token, static_cast<long>(all.size()));
        if (i < 0) throw fail(fmt::format("bad face corner '{}'", token));
        corners.push_back(i);
      }
      if (corners.size() < 3) throw fail("a face needs at least three corners");
      for (std::size_t k = 1; k + 1 < corners.size(); ++k) {  // a fan
        faces.emplace_back(corners[0], corners[k], corners[k + 1]);
        face_line.push_back(number);
      }
    }
  }
  if (in.bad()) throw std::runtime_error(fmt::format("{}: read error", path));
  if (faces.empty())
    throw std::runtime_error(fmt::format("{}: no faces in group '{}'", path, group));
  // Keep the used vertices only, in their order in the file.
  std::vector<int> remap(all.size(), -1);
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k)
      if (faces[f](k) < 0 || faces[f](k) >= static_cast<int>(all.size()))
        throw std::runtime_error(fmt::format("{}:{}: face refers to vertex {} of {}", path,
                                             face_line[f], faces[f](k) + 1, all.size()));
      else
        remap[faces[f](k)] = 0;
  TriangleMesh mesh;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (remap[i] == 0) remap[i] = static_cast<int>(mesh.vertices.size()), mesh.vertices.push_back(all[i]);
  for (const auto& f : faces) mesh.triangles.emplace_back(remap[f(0)], remap[f(1)], remap[f(2)]);
  return mesh;
}

HumanMesh loadMakeHuman(const std::string& obj_path) {
  HumanMesh human;
  human.skin = loadObjGroup(obj_path, "body", 0.1f);
  const auto centroid = [&](const char* group) {
    const TriangleMesh marker = loadObjGroup(obj_path, group, 0.1f);
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    for (const auto& v : marker.vertices) sum += v;
    return Eigen::Vector3f(sum / static_cast<float>(marker.vertices.size()));
  };
  const auto pair = [&](const char* joint, Eigen::Vector3f (&out)[2]) {
    out[0] = centroid(fmt::format("joint-r-{}", joint).c_str());
    out[1] = centroid(fmt::format("joint-l-{}", joint).c_str());
    if (out[0].x() > out[1].x()) std::swap(out[0], out[1]);
  };
  pair("ankle", human.ankle);
  pair("shoulder", human.shoulder);
  pair("hand", human.hand);
  return human;
}

namespace {

/// Plantar flexion: the vertices of each foot (below its ankle, blended over `blend` metres
/// above it so that the skin does not tear) turned about the ankle's left-right axis, toes
/// toward -y.
void flexFeet(const HumanMesh& human, float degrees, std::vector<Eigen::Vector3f>& out) {
  constexpr float kBlend = 0.04f;
  const float mid_x = (human.ankle[0].x() + human.ankle[1].x()) / 2;
  for (auto& v : out) {
    const Eigen::Vector3f& ankle = human.ankle[v.x() < mid_x ? 0 : 1];
    const float w = std::clamp((ankle.y() + kBlend - v.y()) / kBlend, 0.0f, 1.0f);
    if (w <= 0.0f) continue;
    const Eigen::AngleAxisf turn(w * degrees * static_cast<float>(M_PI) / 180.0f, Eigen::Vector3f::UnitX());
    v = ankle + turn * (v - ankle);
  }
}

/// The arms turned about the shoulders so that the wrists come into the shoulders' frontal
/// plane (z = shoulder z), then the hands about the wrists so that they lie in it too. An
/// arm's vertices are those within 8 cm of the shoulder-wrist segment beyond its first tenth,
/// the hand's those past the wrist within 25 cm of it; the shoulder's turn blends in over the
/// upper arm's first quarter so that the armpit stays on the trunk.
void turnArms(const HumanMesh& human, std::vector<Eigen::Vector3f>& out) {
  constexpr float kReach = 0.08f, kHand = 0.25f;
  const auto flatten = [](const Eigen::Vector3f& d) {
    return Eigen::Quaternionf::FromTwoVectors(d, Eigen::Vector3f(d.x(), d.y(), 0.0f));
  };
  const float mid_x = 0.5f * (human.shoulder[0].x() + human.shoulder[1].x());
  for (int side = 0; side < 2; ++side) {
    const Eigen::Vector3f s = human.shoulder[side], arm = human.hand[side] - s;
    const Eigen::Quaternionf full = flatten(arm);
    const float len2 = arm.squaredNorm();
    std::vector<std::size_t> hand;
    Eigen::Vector3f hand_sum = Eigen::Vector3f::Zero();
    for (std::size_t i = 0; i < out.size(); ++i) {
      Eigen::Vector3f& v = out[i];
      if ((v.x() - mid_x) * (s.x() - mid_x) <= 0.0f) continue;  // the other side of the body
      const float t = (v - s).dot(arm) / len2;
      const bool in_hand = t > 1.0f && (v - human.hand[side]).norm() < kHand;
      if (!in_hand && (t < 0.1f || (v - s - std::min(t, 1.0f) * arm).norm() > kReach)) continue;
      const float w = std::clamp((t - 0.1f) / 0.25f, 0.0f, 1.0f);
      v = s + Eigen::Quaternionf::Identity().slerp(w, full) * (v - s);
      if (in_hand) hand.push_back(i), hand_sum += v;
    }
    if (hand.empty()) continue;
    const Eigen::Vector3f wrist = s + full * arm;
    const Eigen::Quaternionf turn = flatten(hand_sum / static_cast<float>(hand.size()) - wrist);
    for (const std::size_t i : hand) out[i] = wrist + turn * (out[i] - wrist);
  }
}

/// A rigid body at rest on the floor z = 0: pitched about the left-right axis (y) to the angle
/// within +-`max_deg` that brings its centre lowest, then lowered onto its lowest point. A
/// standing body laid prone rocks this way until chest and knees both touch. The centre is
/// that of the surface (triangles weighted by area).
void restOnFloor(TriangleMesh& mesh, float max_deg) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double area = 0.0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f &a = mesh.vertices[t(0)], &b = mesh.vertices[t(1)], &c = mesh.vertices[t(2)];
    const double w = 0.5 * (b - a).cross(c - a).norm();
    sum += w * (a + b + c).cast<double>() / 3.0, area += w;
  }
  const Eigen::Vector3f centre = (sum / std::max(area, 1e-12)).cast<float>();
  const auto pitched = [&](float deg, const Eigen::Vector3f& v) {
    const float r = deg * static_cast<float>(M_PI) / 180.0f, c = std::cos(r), s = std::sin(r);
    const Eigen::Vector3f q = v - centre;
    return Eigen::Vector3f(centre.x() + c * q.x() + s * q.z(), v.y(), centre.z() - s * q.x() + c * q.z());
  };
  float best_deg = 0.0f, best_height = kInf;
  for (float deg = -max_deg; deg <= max_deg; deg += 0.25f) {
    float lowest = kInf;  // the centre stays at centre.z(): its height is centre.z() - lowest
    for (const auto& v : mesh.vertices) lowest = std::min(lowest, pitched(deg, v).z());
    if (centre.z() - lowest < best_height - 1e-6f) best_height = centre.z() - lowest, best_deg = deg;
  }
  float lowest = kInf;
  for (auto& v : mesh.vertices) v = pitched(best_deg, v), lowest = std::min(lowest, v.z());
  for (auto& v : mesh.vertices) v.z() -= lowest;
}

/// A lying body is not rigid: its back, calves and heels sink onto the floor where a laid
/// standing mesh bridges them (supine, it rests on the buttocks with heels and head 8-9 cm up,
/// and a low LiDAR sees the floor under its legs). Each 4 cm slice across the long axis (x) is
/// lowered by the height of its underside, taken from the vertices within `half_band` of the
/// axis (trunk and legs, not the arms, which move with their slice) and smoothed over 20 cm
/// (never below the slice's own underside) so that gaps shorter than that (the small of the
/// back, the neck) partly remain.
void settleAlongAxis(TriangleMesh& mesh, float half_band) {
  constexpr float kSlice = 0.04f;
  constexpr int kSmooth = 2;  // slices on each side of the moving average
  float lo = kInf, hi = -kInf, mid_y = 0.0f;
  for (const auto& v : mesh.vertices) lo = std::min(lo, v.x()), hi = std::max(hi, v.x()), mid_y += v.y();
  mid_y /= static_cast<float>(mesh.vertices.size());
  const int n = static_cast<int>((hi - lo) / kSlice) + 1;
  std::vector<float> bottom(n, kInf);
  const auto slice = [&](float x) { return std::clamp(static_cast<int>((x - lo) / kSlice), 0, n - 1); };
  for (const auto& v : mesh.vertices)
    if (std::abs(v.y() - mid_y) <= half_band) bottom[slice(v.x())] = std::min(bottom[slice(v.x())], v.z());
  for (int i = 1; i < n; ++i)  // slices without trunk or legs take their neighbour's
    if (!std::isfinite(bottom[i])) bottom[i] = bottom[i - 1];
  for (int i = n - 2; i >= 0; --i)
    if (!std::isfinite(bottom[i])) bottom[i] = bottom[i + 1];
  std::vector<float> smooth(n, 0.0f);
  for (int i = 0; i < n; ++i) {
    int count = 0;
    for (int k = std::max(0, i - kSmooth); k <= std::min(n - 1, i + kSmooth); ++k)
      if (std::isfinite(bottom[k])) smooth[i] += bottom[k], ++count;
    // Never below the slice's own underside: no part of the band sinks under the floor.
    smooth[i] = std::min(count ? smooth[i] / count : 0.0f, bottom[i]);
  }
  for (auto& v : mesh.vertices) {  // linear between slice centres
    const float f = std::clamp((v.x() - lo) / kSlice - 0.5f, 0.0f, static_cast<float>(n - 1));
    const int i = std::min(static_cast<int>(f), n - 2 < 0 ? 0 : n - 2);
    const float t = n > 1 ? f - static_cast<float>(i) : 0.0f;
    // Between slice centres a vertex may come out a little below the floor (and an arm
    // lower than the trunk beside it): it stops on the floor.
    v.z() = std::max(0.0f, v.z() - (n > 1 ? (1 - t) * smooth[i] + t * smooth[i + 1] : smooth[0]));
  }
}

}  // namespace

LaidMesh layMesh(const HumanMesh& human, const BodyShape& shape, Lying lying) {
  if (human.skin.vertices.empty()) throw InvalidArgument("layMesh: the mesh has no vertices");
  if (lying == Lying::kSide)
    throw InvalidArgument("layMesh: supine or prone only (on its side, the A-pose's arms would stand up)");
  std::vector<Eigen::Vector3f> flexed = human.skin.vertices;
  flexFeet(human, lying == Lying::kProne ? 75.0f : 40.0f, flexed);
  turnArms(human, flexed);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(kInf), hi = -lo;
  for (const auto& v : human.skin.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const float tall = hi.y() - lo.y();
  if (!(tall > 0.0f)) throw InvalidArgument("layMesh: the mesh has no height");
  const float s = shape.stature / tall, girth = s * shape.build;
  const Eigen::Vector3f mid = (lo + hi) / 2;
  LaidMesh out;
  out.mesh.triangles = human.skin.triangles;
  out.mesh.vertices.reserve(flexed.size());
  for (const auto& v : flexed) {
    const float along = (v.y() - lo.y()) * s;  // feet at 0, head at +stature
    const float side = (v.x() - mid.x()) * girth, front = (v.z() - mid.z()) * girth;
    // Proper rotations of the standing frame (x its left, y up, z its front) onto the body
    // frame: supine (front up) or prone (front down).
    if (lying == Lying::kSupine)
      out.mesh.vertices.emplace_back(along, -side, front);
    else
      out.mesh.vertices.emplace_back(along, side, -front);
  }
  restOnFloor(out.mesh, lying == Lying::kProne ? 15.0f : 0.0f);
  settleAlongAxis(out.mesh, 0.15f * shape.stature / 1.75f);
  Eigen::Vector2f head = Eigen::Vector2f::Zero(), feet = Eigen::Vector2f::Zero();
  int n_head = 0, n_feet = 0;
  for (const auto& v : out.mesh.vertices) {
    if (v.x() > 0.875f * shape.stature) head += v.head<2>(), ++n_head;
    if (v.x() < 0.06f * shape.stature) feet += v.head<2>(), ++n_feet;
  }
  if (n_head == 0 || n_feet == 0) throw InvalidArgument("layMesh: the mesh has no head or no feet");
  out.head = head / n_head;
  out.feet = feet / n_feet;
  return out;
}

Footprint rasterizeMesh(const TriangleMesh& mesh, float cell) {
  if (mesh.vertices.empty()) {
    Footprint none;
    none.cell = cell;
    return none;
  }
  Eigen::Vector2f lo(kInf, kInf), hi(-kInf, -kInf);
  for (const auto& v : mesh.vertices) lo = lo.cwiseMin(v.head<2>()), hi = hi.cwiseMax(v.head<2>());
  Footprint fp = Footprint::covering(lo, hi, cell);
  const auto at = [&](int c, int r) -> float& { return fp.height[static_cast<std::size_t>(r) * fp.cols + c]; };
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f &a = mesh.vertices[t(0)], &b = mesh.vertices[t(1)], &c = mesh.vertices[t(2)];
    const Eigen::Vector2f ab = (b - a).head<2>(), ac = (c - a).head<2>();
    const float det = ab.x() * ac.y() - ab.y() * ac.x();
    // A triangle seen edge-on covers no cell centre; on a closed surface its neighbours do.
    if (std::abs(det) < 1e-12f) continue;
    const Eigen::Vector2f tlo = a.head<2>().cwiseMin(b.head<2>()).cwiseMin(c.head<2>());
    const Eigen::Vector2f thi = a.head<2>().cwiseMax(b.head<2>()).cwiseMax(c.head<2>());
    const int c0 = static_cast<int>((tlo.x() - fp.lo.x()) / cell), c1 = static_cast<int>((thi.x() - fp.lo.x()) / cell);
    const int r0 = static_cast<int>((tlo.y() - fp.lo.y()) / cell), r1 = static_cast<int>((thi.y() - fp.lo.y()) / cell);
    for (int r = r0; r <= r1; ++r)
      for (int col = c0; col <= c1; ++col) {
        const Eigen::Vector2f q = fp.lo + Eigen::Vector2f(col + 0.5f, r + 0.5f) * cell - a.head<2>();
        // Barycentric coordinates of the cell centre in the projected triangle.
        const float u = (q.x() * ac.y() - q.y() * ac.x()) / det;
        const float v = (ab.x() * q.y() - ab.y() * q.x()) / det;
        if (u < 0.0f || v < 0.0f || u + v > 1.0f) continue;
        at(col, r) = std::max(at(col, r), a.z() + u * (b.z() - a.z()) + v * (c.z() - a.z()));
      }
  }
  return fp;
}

MeshRaycaster::MeshRaycaster(const TriangleMesh& mesh) {
  const std::size_t n = mesh.triangles.size();
  a_.reserve(n), e1_.reserve(n), e2_.reserve(n);
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f& a = mesh.vertices.at(t(0));
    a_.push_back(a);
    e1_.push_back(mesh.vertices.at(t(1)) - a);
    e2_.push_back(mesh.vertices.at(t(2)) - a);
  }
  if (n > 0) build(0, static_cast<int>(n));
}

int MeshRaycaster::build(int first, int count) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(kInf), hi = -lo;
  Eigen::Vector3f clo = lo, chi = hi;  // bounds of the centroids
  for (int i = first; i < first + count; ++i) {
    for (const Eigen::Vector3f& p : {a_[i], Eigen::Vector3f(a_[i] + e1_[i]), Eigen::Vector3f(a_[i] + e2_[i])})
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const Eigen::Vector3f centroid = a_[i] + (e1_[i] + e2_[i]) / 3;
    clo = clo.cwiseMin(centroid), chi = chi.cwiseMax(centroid);
  }
  nodes_[index].lo = lo, nodes_[index].hi = hi;
  constexpr int kLeaf = 4;
  if (count <= kLeaf) {
    nodes_[index].first = first, nodes_[index].count = count;
    return index;
  }
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  // Median split on the longest axis of the centroids: permute the three arrays together.
  std::vector<int> order(count);
  std::iota(order.begin(), order.end(), first);
  const auto key = [&](int i) { return 3 * a_[i](axis) + e1_[i](axis) + e2_[i](axis); };
  std::nth_element(order.begin(), order.begin() + count / 2, order.end(),
                   [&](int x, int y) { return key(x) < key(y); });
  std::vector<Eigen::Vector3f> a(count), e1(count), e2(count);
  for (int k = 0; k < count; ++k) a[k] = a_[order[k]], e1[k] = e1_[order[k]], e2[k] = e2_[order[k]];
  std::copy(a.begin(), a.end(), a_.begin() + first);
  std::copy(e1.begin(), e1.end(), e1_.begin() + first);
  std::copy(e2.begin(), e2.end(), e2_.begin() + first);
  build(first, count / 2);
  const int right = build(first + count / 2, count - count / 2);
  nodes_[index].right = right;
  return index;
}

namespace {

/// Möller-Trumbore: distance to the triangle (a, a + e1, a + e2) along the ray, or infinity.
float hitTriangle(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Eigen::Vector3f& a,
                  const Eigen::Vector3f& e1, const Eigen::Vector3f& e2) {
  const Eigen::Vector3f p = d.cross(e2);
  const float det = e1.dot(p);
  if (std::abs(det) < 1e-12f) return kInf;
  const float inv = 1.0f / det;
  const Eigen::Vector3f s = o - a;
  const float u = s.dot(p) * inv;
  if (u < 0.0f || u > 1.0f) return kInf;
  const Eigen::Vector3f q = s.cross(e1);
  const float v = d.dot(q) * inv;
  if (v < 0.0f || u + v > 1.0f) return kInf;
  const float t = e2.dot(q) * inv;
  return t > 0.0f ? t : kInf;
}

}  // namespace

float MeshRaycaster::cast(const Eigen::Vector3f& o, const Eigen::Vector3f& d) const {
  if (nodes_.empty()) return kInf;
  const Eigen::Vector3f inv = d.cwiseInverse();
  const auto entry = [&](const Node& n) {  // slab test: where the ray enters the box, or inf
    const Eigen::Vector3f t0 = (n.lo - o).cwiseProduct(inv), t1 = (n.hi - o).cwiseProduct(inv);
    const float near = t0.cwiseMin(t1).maxCoeff(), far = t0.cwiseMax(t1).minCoeff();
    return far >= std::max(near, 0.0f) ? std::max(near, 0.0f) : kInf;
  };
  float best = kInf;
  int stack[64], top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    if (entry(n) >= best) continue;
    if (n.count > 0) {
      for (int i = n.first; i < n.first + n.count; ++i) best = std::min(best, hitTriangle(o, d, a_[i], e1_[i], e2_[i]));
      continue;
    }
    const int self = static_cast<int>(&n - nodes_.data());
    stack[top++] = n.right;
    stack[top++] = self + 1;
  }
  return best;
}

float MeshRaycaster::castBruteForce(const Eigen::Vector3f& o, const Eigen::Vector3f& d) const {
  float best = kInf;
  for (std::size_t i = 0; i < a_.size(); ++i) best = std::min(best, hitTriangle(o, d, a_[i], e1_[i], e2_[i]));
  return best;
}

}  // namespace gppc::sim
