#include "gppc/scan_surface.hpp"

#include <algorithm>
#include <cmath>

#include "gppc/ground_plane.hpp"
#include "morphology.hpp"
#include "ray_cells.hpp"
#include "scan_angles.hpp"
#include "scan_fill.hpp"

namespace gppc {

namespace {

constexpr double kPi = M_PI;
constexpr float kBinDeg = 0.02f;    // elevation histogram bin [deg]
constexpr float kMaxRingDeg = 1.0f; // a run of elevations wider than this is not one beam [deg]
constexpr int kMinRings = 4;
constexpr float kShortEdge = 0.1f;  // edges up to this long may rise steeply (a body's side) [m]

/// The cloud's points as packed floats (x y z each), for the scan angles' four-lane passes.
const float* packedPoints(const CloudView& cloud) {
  static_assert(sizeof(Point3f) == 3 * sizeof(float));
  return cloud.points.empty() ? nullptr : cloud.points.data()->data();
}

/// Ring of each point by elevation angle: runs of occupied histogram bins (gaps of one empty
/// bin allowed) are beams. Returns -1 for points in no ring; `per_ring` receives each ring's
/// points.
std::vector<int> ringsByElevation(const CloudView& cloud, std::vector<int>& per_ring) {
  const int bins = static_cast<int>(std::lround(180.0f / kBinDeg)) + 1;
  std::vector<int> bin_of(cloud.points.size(), -1);
  std::vector<int> count(static_cast<std::size_t>(bins), 0);
  detail::forEachElevationBin(packedPoints(cloud), cloud.points.size(), kBinDeg, bins,
                              [&](std::size_t i, int b) { bin_of[i] = b, ++count[static_cast<std::size_t>(b)]; });
  struct Run {
    int first, last, points;
  };
  std::vector<Run> runs;
  for (int b = 0; b < bins; ++b) {
    if (!count[static_cast<std::size_t>(b)]) continue;
    if (!runs.empty() && b - runs.back().last <= 2) {
      runs.back().last = b, runs.back().points += count[static_cast<std::size_t>(b)];
    } else {
      runs.push_back({b, b, count[static_cast<std::size_t>(b)]});
    }
  }
  int fullest = 0;
  for (const Run& r : runs) fullest = std::max(fullest, r.points);
  // A run too wide is not one beam (an unorganized camera cloud has every elevation); a run
  // with a sliver of the fullest ring's returns is stray points between beams.
  std::vector<int> ring_of_bin(static_cast<std::size_t>(bins), -1);
  per_ring.clear();
  for (const Run& r : runs) {
    if ((r.last - r.first) * kBinDeg > kMaxRingDeg || r.points < std::max(3, fullest / 50)) continue;
    for (int b = r.first; b <= r.last; ++b) ring_of_bin[static_cast<std::size_t>(b)] = static_cast<int>(per_ring.size());
    per_ring.push_back(r.points);
  }
  for (int& b : bin_of)
    if (b >= 0) b = ring_of_bin[static_cast<std::size_t>(b)];
  return bin_of;
}

/// Ring of each point from the driver's ring numbers, made consecutive (a ring that returned
/// nothing leaves no gap). Returns -1 for non-finite points; `per_ring` receives each ring's
/// points.
std::vector<int> ringsByField(const CloudView& cloud, std::vector<int>& per_ring) {
  std::vector<int> rank(65536, -1);
  for (std::size_t i = 0; i < cloud.points.size(); ++i)
    if (isFinite(cloud.points[i])) rank[cloud.rings[i]] = 0;
  int rings = 0;
  for (int& r : rank)
    if (r == 0) r = rings++;
  per_ring.assign(static_cast<std::size_t>(rings), 0);
  std::vector<int> ring(cloud.points.size(), -1);
  for (std::size_t i = 0; i < cloud.points.size(); ++i)
    if (isFinite(cloud.points[i])) ++per_ring[static_cast<std::size_t>(ring[i] = rank[cloud.rings[i]])];
  return ring;
}

}  // namespace

ScanImage organizeScan(const CloudView& cloud) {
  ScanImage image;
  if (cloud.organized()) {
    image.rings = cloud.height, image.columns = cloud.width;
    image.index.resize(cloud.points.size());
    for (std::size_t i = 0; i < cloud.points.size(); ++i)
      image.index[i] = isFinite(cloud.points[i]) ? static_cast<std::int32_t>(i) : -1;
    return image;
  }
  std::vector<int> per_ring;  // points of each ring
  const std::vector<int> ring = cloud.rings.size() == cloud.points.size() && !cloud.rings.empty()
                                    ? ringsByField(cloud, per_ring)
                                    : ringsByElevation(cloud, per_ring);
  const int rings = static_cast<int>(per_ring.size());
  if (rings < kMinRings) return {};

  // Azimuth step: the median gap between the returns of the fullest ring.
  const int fullest = static_cast<int>(std::max_element(per_ring.begin(), per_ring.end()) - per_ring.begin());
  std::vector<double> azimuths;
  for (std::size_t i = 0; i < ring.size(); ++i)
    if (ring[i] == fullest) azimuths.push_back(std::atan2(cloud.points[i].y(), cloud.points[i].x()));
  std::sort(azimuths.begin(), azimuths.end());
  std::vector<double> gaps;
  for (std::size_t i = 1; i < azimuths.size(); ++i)
    if (azimuths[i] - azimuths[i - 1] > 1e-6) gaps.push_back(azimuths[i] - azimuths[i - 1]);
  if (gaps.size() < 8) return {};
  std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
  const double step = gaps[gaps.size() / 2];
  const int columns = static_cast<int>(std::lround(2.0 * kPi / step));
  if (columns < 16 || columns > 100000) return {};
  // Columns are centred on the firing azimuths: their phase is the circular mean of the
  // fullest ring's azimuths modulo the step.
  double s = 0.0, c = 0.0;
  for (const double a : azimuths) s += std::sin(2.0 * kPi * a / step), c += std::cos(2.0 * kPi * a / step);
  const double phase = std::atan2(s, c) / (2.0 * kPi);

  image.rings = rings, image.columns = columns, image.wraps = true;
  image.index.assign(static_cast<std::size_t>(rings) * columns, -1);
  detail::forEachAzimuthColumn(
      packedPoints(cloud), ring.size(), step, phase, columns,
      [&](std::size_t i) { return ring[i] >= 0; },  // in a ring: finite
      [&](std::size_t i, int col) {
        const Point3f& p = cloud.points[i];
        auto& slot = image.index[static_cast<std::size_t>(ring[i]) * columns + col];
        // Two returns in one slot (a ring's step a little off the median): keep the nearer.
        if (slot < 0 || p.squaredNorm() < cloud.points[static_cast<std::size_t>(slot)].squaredNorm())
          slot = static_cast<std::int32_t>(i);
      });
  return image;
}

GridMap fillScanSurface(GridMap grid, const CloudView& cloud, const ScanImage& image,
                        const Plane& plane, const GroundConfig& ground,
                        const ProjectionConfig& projection, const ScanConfig& scan,
                        float max_range) {
  return detail::fillScanSurface(std::move(grid), cloud, image, plane, ground, projection, scan, max_range, nullptr);
}

namespace detail {

GridMap fillScanSurface(GridMap grid, const CloudView& cloud, const ScanImage& image, const Plane& plane,
                        const GroundConfig& ground, const ProjectionConfig& projection, const ScanConfig& scan,
                        float max_range, const std::uint8_t* obstacles) {
  if (grid.cols == 0 || image.rings < 2 || image.columns < 2) return grid;
  if (image.index.size() != static_cast<std::size_t>(image.rings) * image.columns)
    throw InvalidArgument("scan image size differs from its rings x columns");
  const GroundFrame frame = GroundFrame::fromPlane(plane);
  struct Vertex {
    float col, row, h;  // fractional cell coordinates (cell centres are integers), height
  };
  // This thread's buffers, kept between scans (a 128-beam scan has 260,000 slots): a vertex is
  // read only where `kept` is 1, so only `kept` is cleared.
  thread_local std::vector<Vertex> vertex_buffer;
  thread_local std::vector<std::uint8_t> kept_buffer;
  const std::size_t slots = image.index.size();
  if (vertex_buffer.size() < slots) vertex_buffer.resize(slots);
  kept_buffer.assign(slots + 8, 0);  // 8 more: the quad loop reads eight flags at a time
  std::vector<Vertex>& vertex = vertex_buffer;
  const std::uint8_t* kept = kept_buffer.data();
  for (std::size_t i = 0; i < slots; ++i) {
    if (image.index[i] < 0) continue;
    // Most returns are the floor's: with the rasterization's obstacle bits they are passed
    // over without their height (a 128-beam scan: 230.3 -> 224.4 M instructions in 3 frames).
    const auto at = static_cast<std::size_t>(image.index[i]);
    if (obstacles && !(obstacles[at / 8] >> (at % 8) & 1u)) continue;
    const Point3f& p = cloud.points[at];
    if (!isFinite(p)) continue;
    const float h = plane.signedDistance(p);
    if (!(h >= std::max(groundBand(ground, p), projection.min_height) && h <= projection.max_height)) continue;
    const Eigen::Vector2f uv = frame.toPlane(p);
    if (uv.squaredNorm() > max_range * max_range) continue;  // as projectAboveGround drops it
    const Eigen::Vector2f c = grid.toCell(uv);
    vertex[i] = {c.x(), c.y(), h};
    kept_buffer[i] = 1;
  }
  const float cell = grid.cell_size;
  const float short2 = (kShortEdge / cell) * (kShortEdge / cell);
  const auto edgeOk = [&](const Vertex& a, const Vertex& b, float max_len) {
    const float dc = a.col - b.col, dr = a.row - b.row;
    const float len2 = dc * dc + dr * dr;
    const float max_cells = max_len / cell;
    return len2 <= max_cells * max_cells && (len2 <= short2 || std::abs(a.h - b.h) <= scan.max_step);
  };
  // The grid's layers and size by value: after a byte store the compiler would load them again.
  const auto mark = [occupied = grid.occupied.data(), free = grid.free.data(), max_height = grid.max_height.data(),
                     cols = grid.cols, rows = grid.rows](int col, int row, float h) {
    if (col < 0 || row < 0 || col >= cols || row >= rows) return;  // GridMap::contains
    const std::size_t i = static_cast<std::size_t>(row) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(col);
    occupied[i] = 1;
    free[i] = 0;
    max_height[i] = std::max(max_height[i], h);
  };
  // Edges are drawn as well as the inside, so that slivers narrower than a cell leave no gaps.
  const auto drawEdge = [&](const Vertex& a, const Vertex& b) {
    const float len = std::hypot(a.col - b.col, a.row - b.row);
    const int steps = std::max(1, static_cast<int>(std::ceil(2.0f * len)));
    detail::forEachSegmentPoint(a.col, a.row, a.h, b.col, b.row, b.h, steps, mark);
  };
  const auto fillTriangle = [&](const Vertex& a, const Vertex& b, const Vertex& c) {
    const float area = (b.col - a.col) * (c.row - a.row) - (c.col - a.col) * (b.row - a.row);
    if (std::abs(area) > 1e-6f) {
      const int c0 = static_cast<int>(std::ceil(std::min({a.col, b.col, c.col})));
      const int c1 = static_cast<int>(std::floor(std::max({a.col, b.col, c.col})));
      const int r0 = static_cast<int>(std::ceil(std::min({a.row, b.row, c.row})));
      const int r1 = static_cast<int>(std::floor(std::max({a.row, b.row, c.row})));
      for (int r = r0; r <= r1; ++r)
        for (int q = c0; q <= c1; ++q) {
          // Barycentric coordinates of the cell centre (q, r).
          const float wb = ((q - a.col) * (c.row - a.row) - (c.col - a.col) * (r - a.row)) / area;
          const float wc = ((b.col - a.col) * (r - a.row) - (q - a.col) * (b.row - a.row)) / area;
          const float wa = 1.0f - wb - wc;
          if (wa >= -1e-4f && wb >= -1e-4f && wc >= -1e-4f) mark(q, r, wa * a.h + wb * b.h + wc * c.h);
        }
    }
    drawEdge(a, b), drawEdge(b, c), drawEdge(c, a);
  };
  const int last_column = image.wraps ? image.columns : image.columns - 1;
  const auto slot = [&](int ring, int column) { return static_cast<std::size_t>(ring) * image.columns + column; };
  for (int k = 0; k + 1 < image.rings; ++k)
    for (int j = 0; j < last_column; ++j) {
      const int j1 = (j + 1) % image.columns;
      // Both triangles of quad j need b = (k, j1) and c = (k + 1, j): eight quads without
      // them (most of a scan, the floor) are passed over at once, short of the wrap.
      if (j + 9 <= image.columns && (detail::load8(kept + slot(k, j + 1)) & detail::load8(kept + slot(k + 1, j))) == 0) {
        j += 7;
        continue;
      }
      const std::size_t ia = slot(k, j), ib = slot(k, j1), ic = slot(k + 1, j), id = slot(k + 1, j1);
      if (!kept[ib] || !kept[ic]) continue;
      const Vertex &a = vertex[ia], &b = vertex[ib], &c = vertex[ic], &d = vertex[id];
      // Quad a b / c d: triangles a-b-c and b-d-c; a-b and c-d run along rings, the rest across.
      if (kept[ia] && edgeOk(a, b, scan.max_column_gap) && edgeOk(a, c, scan.max_ring_gap) &&
          edgeOk(b, c, scan.max_ring_gap))
        fillTriangle(a, b, c);
      if (kept[id] && edgeOk(c, d, scan.max_column_gap) && edgeOk(b, d, scan.max_ring_gap) &&
          edgeOk(b, c, scan.max_ring_gap))
        fillTriangle(b, d, c);
    }
  return grid;
}

}  // namespace detail

}  // namespace gppc
