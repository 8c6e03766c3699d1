#include "gppc/body_matcher.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <thread>
#include <type_traits>
#include <unordered_map>

#include <fmt/format.h>
#if defined(GPPC_AVX2_KERNELS)
#include <immintrin.h>
#endif

#include "cpu_features.hpp"
#include "credit_bound.hpp"
#include "lanes.hpp"
#include "morphology.hpp"
#include "point_stats.hpp"
#include "ray_cells.hpp"
#include "rounding.hpp"

namespace gppc {

namespace {

constexpr float kPi = static_cast<float>(M_PI);

// Evidence weights of the score (see the class comment). Chosen with `gppc eval`.
constexpr float kOccupiedBase = 0.5f;     // an occupied body cell, whatever its height
constexpr float kHeightWeight = 0.5f;     // ... plus this much when its height agrees
constexpr float kHeightTolerance = 0.12f; // height disagreement that earns nothing [m]
constexpr float kFreePenalty = 1.0f;      // a body cell seen as bare floor, far from anything
constexpr float kNearFreePenalty = 0.2f;  // ... or within kNear of an occupied cell: misaligned limbs
constexpr float kNear = 0.04f;            // [m]
constexpr float kGroupGap = 0.4f;         // pieces up to twice this apart are also searched as one body [m]
constexpr float kGroupExtent = 2.3f;      // ... when together they are no longer than this [m]
constexpr float kMaxSearchReach = 0.44f;  // farthest position searched from a seed's centre [m]
constexpr float kSplitArea = 0.6f;        // regions larger than this [m^2] are also searched by halves
constexpr int kClose = 2;                 // closing radius [cells]: rows of a far, grazing body are 2-3 cm apart
constexpr float kMinKnown = 0.3f;         // known share of a template below which no more credit
constexpr float kRingPenalty = 0.5f;      // an occupied cell just outside the body
constexpr float kRingWidth = 0.08f;       // [m]
constexpr int kCoarseAngleStride = 2;     // coarse search in 2 rotation steps (10 deg)
constexpr int kCoarsePositionStride = 2;  // ... and 2 coarse cells (8 cm)
constexpr float kCoarseFloor = 0.7f;      // coarse placements below this share of the threshold are dropped
constexpr float kSliceLength = 0.1f;      // body slices across the long axis, for the relief factor [m]
constexpr float kSliceMinArea = 0.003f;   // a slice counts when this much of it is seen occupied [m^2]
constexpr float kFlatRelief = 0.004f;     // spread of slice tops of an extruded shape (box, carpet, bench) [m]
constexpr float kBodyRelief = 0.012f;     // ... and the spread from which a shape counts as a body [m]
constexpr int kMaxSlices = 32;
constexpr int kScreenRows = 4;            // placements are screened on 1 template row in 4
// A placement whose sample scores under this share of the bar is dropped. An approximation
// (the sample is an estimate): on 127 scenes (seed 5000 and real) it changed no detection with
// a sample of every 8th body cell, and on 346 (seed 5000, every protocol) the row sample gives
// the same detections as that one.
constexpr float kCoarseScreen = 0.8f;
constexpr float kRefineScreen = 0.9f;
constexpr float kProfileWeight = 0.1f;    // share of the score's factor given to the height profile
constexpr float kReliefWeight = 0.8f;     // ... and to the relief (the rest is constant)
// The first pass of placementScoreAt() sums whole units of the score in 16-bit lanes: a unit is
// 1 / kScoreUnits of one cell's full credit, and heights are in kHeightUnit. The weights are whole
// units (0.5 = 120, 1 = 240, 0.2 = 48) and a height that disagrees by d millimetres earns 120 - d
// units, so the first pass's sums are exact for heights rounded to the millimetre (the shape
// factor's pass reads the heights as they are).
constexpr int kScoreUnits = 240;
constexpr float kHeightUnit = 0.001f;  // [m]
constexpr int kCreditUnits = static_cast<int>(kHeightWeight * kScoreUnits + 0.5f);
static_assert(kCreditUnits == static_cast<int>(kHeightTolerance / kHeightUnit + 0.5f),
              "a millimetre of height disagreement must cost one unit of credit");
/// The AVX2 first pass's blocks: sixteen 16-bit cells (firstPassAvx2()).
constexpr int kWideLanes16 = 16;
/// The most cells a block reads from its first: a level's arrays and pads hold that many past
/// every cell a placement can reach.
constexpr int kReadLanes = kWideLanes16;
constexpr int kFlushBlocks = 128;  // 16-bit lanes hold this many blocks' sums (128 * 240 < 2^15)
/// A weight in the first pass's units.
std::int16_t scoreUnits(float x) { return static_cast<std::int16_t>(detail::roundHalfAway(x * kScoreUnits)); }
// Heights that bound a template's [kHeightUnit]: a template whose highest cell is at most
// kCapHeights[k] is bounded with the level's k-th cap (lane k of LevelMap::bound_prefix).
constexpr std::array<int, 3> kCapHeights = {300, 400, 520};
constexpr float kShadowTop = 0.35f;       // highest obstacle whose shadow may hide part of a body [m]
constexpr float kMaxShadow = 3.0f;        // longest shadow followed [m]

enum : std::uint8_t { kUnknown = 0, kOccupied = 1, kFree = 2, kNearFree = 3, kOccluded = 4 };

/// kLanes cells along one grid row from offset (dc, dr) of the placement's cell, the first
/// `lanes` of them template cells (a run of template cells along a row is cut into blocks).
struct Block {
  std::int16_t dc, dr;
  std::uint8_t lanes;
};
/// Cells [dc, dc + length) of row dr from the placement's cell: a run of template cells.
struct Run {
  std::int16_t dc, dr, length;
};
/// A template rotated and sampled on one level's cells, as blocks of cells along the grid's
/// rows, so that the matcher reads the grid several contiguous cells at a time: the first pass
/// of placementScoreAt() eight 16-bit cells (the wide blocks), the shape factor's four floats.
struct Rotated {
  // The body for the first pass: the screening sample's blocks first (rows dr = 0 mod
  // kScreenRows), then the other rows.
  std::vector<Block> wide;
  std::vector<std::int16_t> wide_h;  // expected height of each block's cells [kHeightUnit]
  std::size_t wide_screen_blocks = 0;  // blocks of the screening sample
  std::vector<std::uint32_t> wide_cells_before;  // body cells in the blocks before each (and all)
  // The same, kWideLanes16 cells a block, for the AVX2 first pass.
  std::vector<Block> wide16;
  std::vector<std::int16_t> wide16_h;
  std::size_t wide16_screen_blocks = 0;
  std::vector<std::uint32_t> wide16_cells_before;
  std::vector<Block> wide_ring;        // the ring
  std::vector<Run> runs;               // the body's runs, for the cap bound and the ring
  std::vector<Run> hull_runs;          // the runs of the body and its ring together
  int cap = -1;                        // its cap (kCapHeights), -1: none bounds it
  // The body for the shape factor, kLanes cells a block.
  std::vector<Block> body;
  std::vector<float> h;             // expected height of each block's cells [m]
  std::vector<std::uint8_t> slice;  // ... and its kSliceLength slice along the long axis
  std::size_t cells = 0;            // body cells
  int slices = 0;
  int slice_min_cells = 1;  // occupied cells that make a slice count
  // Bounding box of the cells read (a block's unused lanes included).
  int lo_dc = 0, hi_dc = 0, lo_dr = 0, hi_dr = 0;
};

/// Height of a cell that is not occupied, far from any template height: it earns no height
/// credit, so that the matcher's inner loop needs no branch on the state.
constexpr float kNoHeight = 1e4f;

using detail::absOf;
using detail::broadcast;
using detail::LaneMask;
using detail::anyLane;
using detail::Bytes;
using detail::kByteLanes;
using detail::loadBytes;
using detail::nonZero;
using detail::onesWhereEqual;
using detail::storeBytes;
using detail::kLanes;
using detail::kWideLanes;
using detail::Lanes;
using detail::loadLanes;
using detail::loadWide;
using detail::maxOf;
using detail::positivePart;
using detail::sumOfLanes;
using detail::sumOfWide;
using detail::WideLanes;

/// Height of a cell that is not occupied in the first pass's units: far from any template
/// height, it earns no credit.
constexpr std::int16_t kNoHeightUnits = 30000;
/// A height [m] in the first pass's units.
std::int16_t heightUnits(float h) {
  // Clamped before it is rounded, so that no height converts out of range (undefined: an
  // infinite one, in a grid built by hand), and a NaN is 0. roundHalfAway is std::lround inline
  // (a libm call per occupied cell of every level otherwise).
  const float q = std::clamp(h / kHeightUnit, -1.0f, 20001.0f);
  return q == q ? static_cast<std::int16_t>(std::clamp(detail::roundHalfAway(q), 0L, 20000L)) : std::int16_t{0};
}

/// Off-window cells kept on each side of a level, so that placements there need no bounds
/// checks (see LevelMap::pack()).
struct Pads {
  int left = 0, top = 0, right = 0, bottom = 0;
};

/// Prefix sums of a level's cells, side by side (see LevelMap::bound_prefix): lanes 0-2 the
/// caps' sums, lane kCounts the known cells (bits 0-15) and the occupied cells (bits 16-31).
/// Unsigned, so that sums wrap: a run's sum is the difference of two entries, whose true value
/// (a cap's, which may be negative, read as std::int32_t) fits, however far along its row the
/// entries' own sums have wrapped.
using PrefixLanes = std::uint32_t __attribute__((vector_size(16)));
constexpr int kCounts = 3;
/// The known and the occupied cells of a sum's kCounts lane. Each count of a template's runs is
/// at most its hull's cells, under 2^16 (the BodyMatcher checks), so neither spills into the other.
int knownOf(const PrefixLanes& sums) { return static_cast<int>(sums[kCounts] & 0xFFFFu); }
int occupiedOf(const PrefixLanes& sums) { return static_cast<int>(sums[kCounts] >> 16); }

/// The grid at one resolution, as cell states and heights, and laid out for the matcher's
/// inner loop: one array per quantity, so that a run of template cells reads contiguous
/// memory, and no branch on the cell's state.
struct LevelMap {
  int x0 = 0, y0 = 0;      // the level's cells of the window [x0, x0 + cols) x [y0, y0 + rows)
  int cols = 0, rows = 0;  // ... of the grid at this resolution (see matchArea())
  std::vector<std::uint8_t> state;  // by window cell: (y - y0) * cols + x - x0
  std::vector<float> height;
  /// Per cell, with `pad` off-window cells on each side (unknown: what the bounds-checked
  /// reads of placementScoreAt() give a cell off the window, so the pads change no score, only
  /// which placements need the checks): cell (x, y) is at at(x, y).
  std::vector<float> top;       // height where occupied, else kNoHeight
  std::vector<float> occupied;  // 1 where occupied, else 0
  bool avx2 = false;            // placements sum their first pass with firstPassAvx2()
  // For the first pass, in its units (see kScoreUnits):
  std::vector<std::int16_t> top_units;   // height where occupied, else kNoHeightUnits
  std::vector<std::int16_t> evidence;    // what a body cell here adds to the sum, before the height credit
  std::vector<std::int16_t> known;       // 1 where seen (occupied or free), else 0
  std::vector<std::int16_t> occupied_wide;  // 1 where occupied, else 0
  /// With caps (the half-resolution level): along each padded row, prefix sums of the most a
  /// body cell here can add to the first pass's sum for a template no higher than
  /// kCapHeights[k] (lane k), and of the known and the occupied cells (lane kCounts), side by
  /// side in one entry. A run's sums are then two reads: the cap bound and the ring's count in
  /// placementScoreAt(). Entry (x, y) is at prefixAt(x, y); rows have stride + 1 entries. One
  /// array for the three caps (it was one each): the runs' reads miss the first-level cache
  /// less, since the templates of every cap read the same entries.
  std::vector<PrefixLanes> bound_prefix;
  Pads pad;
  int stride = 0;                // cols + pad.left + pad.right
  float occluded_credit = 0.0f;  // what a body cell in the shadow of an obstacle earns
  void pack(const Pads& pads, bool caps = false);
  [[nodiscard]] std::ptrdiff_t prefixAt(int x, int y) const {
    return static_cast<std::ptrdiff_t>(y - y0 + pad.top) * (stride + 1) + x - x0 + pad.left;
  }
  [[nodiscard]] std::ptrdiff_t at(int x, int y) const {
    return static_cast<std::ptrdiff_t>(y - y0 + pad.top) * stride + x - x0 + pad.left;
  }
  [[nodiscard]] bool contains(int x, int y) const {
    return x >= x0 && y >= y0 && x < x0 + cols && y < y0 + rows;
  }
};

void LevelMap::pack(const Pads& pads, bool caps) {
  // By state: kUnknown, kOccupied, kFree, kNearFree, kOccluded (see placementScore()).
  const std::int16_t evidence_of[] = {0, scoreUnits(kOccupiedBase), scoreUnits(-kFreePenalty),
                                      scoreUnits(-kNearFreePenalty), scoreUnits(occluded_credit)};
  pad = pads;
  stride = cols + pad.left + pad.right;
  const int padded_rows = rows + pad.top + pad.bottom;
  // kReadLanes extra cells at the end: the last run's block may read past the last row's margin.
  const std::size_t size = static_cast<std::size_t>(stride) * padded_rows + kReadLanes;
  detail::assignFilled(top, size, kNoHeight);
  detail::assignFilled(occupied, size, 0.0f);
  detail::assignFilled(top_units, size, kNoHeightUnits);
  detail::assignFilled(evidence, size, std::int16_t{0});
  detail::assignFilled(known, size, std::int16_t{0});
  detail::assignFilled(occupied_wide, size, std::int16_t{0});
  // The arrays hold an unknown cell's values; a row's evidence and known flags are written
  // eight cells at a time, and its occupied cells' values one by one.
  const auto set_occupied = [&](std::size_t i, std::ptrdiff_t j) {
    top[j] = height[i];
    occupied[j] = 1.0f;
    top_units[j] = heightUnits(height[i]);
    occupied_wide[j] = 1;
  };
  const WideLanes free_units = WideLanes{} + evidence_of[kFree], occupied_units = WideLanes{} + evidence_of[kOccupied];
  const WideLanes near_units = WideLanes{} + evidence_of[kNearFree], occluded_units = WideLanes{} + evidence_of[kOccluded];
  for (int y = 0; y < rows; ++y) {
    const std::size_t i0 = static_cast<std::size_t>(y) * cols;
    const std::ptrdiff_t j0 = at(x0, y0 + y);
    const std::uint8_t* st = state.data() + i0;
    int x = 0;
    for (; x + kWideLanes <= cols; x += kWideLanes) {
      const WideLanes s = detail::widen(st + x);
      const auto is = [s](std::int16_t v) { return s == v; };  // -1 where the state is v
      const WideLanes occ = is(kOccupied);
      const WideLanes e = (occ & occupied_units) | (is(kFree) & free_units) | (is(kNearFree) & near_units) |
                          (is(kOccluded) & occluded_units);
      const WideLanes k = ~(is(kUnknown) | is(kOccluded)) & 1;
      std::memcpy(evidence.data() + j0 + x, &e, sizeof e);
      std::memcpy(known.data() + j0 + x, &k, sizeof k);
      if (!anyLane(occ)) continue;
      for (int l = 0; l < kWideLanes; ++l)
        if (st[x + l] == kOccupied) set_occupied(i0 + x + l, j0 + x + l);
    }
    for (; x < cols; ++x) {
      evidence[j0 + x] = evidence_of[st[x]];
      known[j0 + x] = st[x] != kUnknown && st[x] != kOccluded;
      if (st[x] == kOccupied) set_occupied(i0 + x, j0 + x);
    }
  }
  bound_prefix.clear();
  if (!caps) return;
  // A cell seen occupied at height h earns at most the full credit when h <= H, less a unit
  // per millimetre above (a template cell of expected height e <= H earns 120 - |h - e| units):
  // an upper bound of its sum for every template no higher than H. The others' are exact.
  // Off the grid every cell adds 0: the pad rows' sums are 0, the left pad's 0 and the right
  // pad's the row's total, so only the grid's cells are summed, all caps in one pass.
  const std::size_t entries = static_cast<std::size_t>(padded_rows) * (stride + 1);
  bound_prefix.assign(entries, PrefixLanes{});
  static_assert(kCapHeights.size() == kCounts);
  for (int y = 0; y < rows; ++y) {
    const std::size_t cell = static_cast<std::size_t>(at(x0, y0 + y));
    PrefixLanes* out = bound_prefix.data() + prefixAt(x0, y0 + y) + 1;
    PrefixLanes sum{};
    for (int x = 0; x < cols + pad.right; ++x) {
      if (x < cols) {
        const std::size_t j = cell + static_cast<std::size_t>(x);
        const int e = evidence[j], h = top_units[j];
        const bool occ = occupied_wide[j] != 0;
        const auto capped = [&](int k) {
          return static_cast<std::uint32_t>(e + (occ ? std::max(0, kCreditUnits - std::max(0, h - kCapHeights[k])) : 0));
        };
        sum += PrefixLanes{capped(0), capped(1), capped(2),
                           static_cast<std::uint32_t>(known[j]) | static_cast<std::uint32_t>(occ) << 16};
      }
      out[x] = sum;
    }
  }
}

/// Buffers of the whole-grid passes, kept between calls on one thread. A LiDAR's grid has over
/// a million cells, and fresh pages for every frame cost more than the passes themselves (page
/// faults took about 50 of 135 ms per cluttered 64-beam scan on this machine).
struct Scratch {
  std::vector<std::uint8_t> inv, crop, dilated, closed, occ, near, region_crop, joined;
};
Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

using detail::dilateBox;
using detail::floorOfLanes;
using detail::load8;

/// Template t rotated by theta, sampled on cells of size `cell` (nearest source cell). Its
/// ring: the cells within kRingWidth (a square neighbourhood) of the body that are not body.
/// With wide16, also its blocks of sixteen cells for the AVX2 first pass.
Rotated rotateTemplate(const BodyTemplate& t, float src_cell, float theta, float cell, bool wide16) {
  const float reach = 0.5f * std::hypot(t.cols, t.rows) * src_cell + kRingWidth + cell;
  const int R = static_cast<int>(std::ceil(reach / cell));
  const int side = 2 * R + 1;
  // kLanes cells more: a row's last four cells may run past the last row (written as zeros).
  const std::size_t canvas_cells = static_cast<std::size_t>(side) * side;
  std::vector<float> canvas(canvas_cells + kLanes, 0.0f);
  std::vector<std::uint8_t> body(canvas_cells + kLanes, 0);
  std::vector<std::uint8_t> slice(canvas_cells + kLanes, 0);
  const float half_length = 0.5f * static_cast<float>(t.cols) * src_cell;
  const float c = std::cos(theta), s = std::sin(theta);
  // Along each row, only the offsets whose body-frame position can fall on the template: within
  // two source cells more than its half extents, x = (c dc + s dr) cell and y = (-s dc + c dr)
  // cell bound dc to an interval (the rest of the square, up to nine tenths of it for a long
  // template, was a third of building the bank).
  const float ax = (0.5f * static_cast<float>(t.cols) + 2.0f) * src_cell / cell;
  const float ay = (0.5f * static_cast<float>(t.rows) + 2.0f) * src_cell / cell;
  const auto within = [](float coef, float rest, float a, float& lo, float& hi) {
    // coef * dc + rest in [-a, a]
    if (std::abs(coef) < 1e-3f) {
      if (std::abs(rest) > a + 1.0f) lo = 1.0f, hi = -1.0f;  // none
      return;
    }
    const float p = (-a - rest) / coef, q = (a - rest) / coef;
    lo = std::max(lo, std::min(p, q)), hi = std::min(hi, std::max(p, q));
  };
  // The body's bounding box in offsets, then grown by the ring: the scans below stay in it.
  struct {
    int lo_c, hi_c, lo_r, hi_r;
  } span{R, -R, R, -R};
  for (int dr = -R; dr <= R; ++dr) {
    float lo = static_cast<float>(-R), hi = static_cast<float>(R);
    within(c, s * static_cast<float>(dr), ax, lo, hi);
    within(-s, c * static_cast<float>(dr), ay, lo, hi);
    if (lo > hi) continue;
    const int first = std::max(-R, static_cast<int>(std::floor(lo)) - 1);
    const int last = std::min(R, static_cast<int>(std::ceil(hi)) + 1);
    // Four offsets at a time, each lane the scalar arithmetic in the same order (construction
    // rotates 6,000 templates: this loop was a third of it).
    const Lanes s_dr = broadcast(s * static_cast<float>(dr)), c_dr = broadcast(c * static_cast<float>(dr));
    for (int dc = first; dc <= last; dc += kLanes) {
      const Lanes d = broadcast(static_cast<float>(dc)) + Lanes{0.0f, 1.0f, 2.0f, 3.0f};  // exact
      // Body-frame position of the grid offset: R(-theta) * offset.
      const Lanes x = (broadcast(c) * d + s_dr) * cell, y = (broadcast(-s) * d + c_dr) * cell;
      const LaneMask sc = floorOfLanes(x / src_cell + 0.5f) + t.cols / 2;
      const LaneMask sr = floorOfLanes(y / src_cell + 0.5f) + t.rows / 2;
      // Offsets within the row's interval whose source cell is on the template; the others
      // are written as zeros, which they are. A lane past the row's last offset lands on a cell
      // of this row that is not visited, or past the canvas row's end on one of the next row,
      // which is visited (and written) later if at all: rows go in order, each offset once.
      const LaneMask on = (sc >= 0) & (sr >= 0) & (sc < t.cols) & (sr < t.rows) & (LaneMask{0, 1, 2, 3} <= last - dc);
      if (detail::laneBits(on) == 0) continue;
      const LaneMask from = on ? sr * t.cols + sc : LaneMask{};
      const Lanes h = Lanes{t.height[static_cast<std::size_t>(from[0])], t.height[static_cast<std::size_t>(from[1])],
                            t.height[static_cast<std::size_t>(from[2])], t.height[static_cast<std::size_t>(from[3])]};
      const Lanes height = on ? h : Lanes{};
      // Templates lie along their columns (the stature axis): the slice, truncated, clamped.
      const LaneMask along = __builtin_convertvector((x + half_length) / kSliceLength, LaneMask);
      const LaneMask slice_of = on ? (along < 0 ? LaneMask{} : along > kMaxSlices - 1 ? LaneMask{} + (kMaxSlices - 1) : along)
                                   : LaneMask{};
      const std::size_t i = static_cast<std::size_t>(dr + R) * side + static_cast<std::size_t>(dc + R);
      std::memcpy(canvas.data() + i, &height, sizeof height);
      const LaneMask is_body = height > 0.0f;
      using Bytes4 = std::uint8_t __attribute__((vector_size(4)));
      const Bytes4 body_bytes = __builtin_convertvector(-is_body, Bytes4), slice_bytes = __builtin_convertvector(slice_of, Bytes4);
      std::memcpy(body.data() + i, &body_bytes, sizeof body_bytes);
      std::memcpy(slice.data() + i, &slice_bytes, sizeof slice_bytes);
      if (const int bits = detail::laneBits(is_body))
        span.lo_c = std::min(span.lo_c, dc + __builtin_ctz(static_cast<unsigned>(bits))),
        span.hi_c = std::max(span.hi_c, dc + 31 - __builtin_clz(static_cast<unsigned>(bits))),
        span.lo_r = std::min(span.lo_r, dr), span.hi_r = std::max(span.hi_r, dr);
    }
  }
  const int ring = std::max(1, static_cast<int>(std::lround(kRingWidth / cell)));
  span = {std::max(-R, span.lo_c - ring), std::min(R, span.hi_c + ring), std::max(-R, span.lo_r - ring),
          std::min(R, span.hi_r + ring)};
  // The body dilated by the ring, over the body's box grown by it: the rest of the canvas, all
  // zeros, is never read, and the canvas's square, which holds the template at any rotation, is
  // larger than the box.
  std::vector<std::uint8_t> near(canvas_cells, 0);
  if (span.lo_c <= span.hi_c && span.lo_r <= span.hi_r) {
    const int w = span.hi_c - span.lo_c + 1, h = span.hi_r - span.lo_r + 1;
    const auto at = [&](int dc, int dr) { return static_cast<std::size_t>(dr + R) * side + static_cast<std::size_t>(dc + R); };
    std::vector<std::uint8_t> box(static_cast<std::size_t>(w) * h), grown;
    for (int r = 0; r < h; ++r) std::memcpy(box.data() + static_cast<std::size_t>(r) * w, body.data() + at(span.lo_c, span.lo_r + r), w);
    dilateBox(box, w, h, ring, grown);
    for (int r = 0; r < h; ++r) std::memcpy(near.data() + at(span.lo_c, span.lo_r + r), grown.data() + static_cast<std::size_t>(r) * w, w);
  }
  Rotated out;
  out.slice_min_cells = std::max(2, static_cast<int>(std::lround(kSliceMinArea / (cell * cell))));
  // The runs of the cells where `is` (a canvas of 0s and 1s) is 1, row by row, each row's from
  // left to right; eight cells without one are passed over at once.
  const auto runsOf = [&](const std::vector<std::uint8_t>& is) {
    std::vector<Run> runs;
    for (int dr = span.lo_r; dr <= span.hi_r; ++dr) {
      const std::uint8_t* row = is.data() + static_cast<std::ptrdiff_t>(dr + R) * side + R;  // row[dc]
      for (int dc = span.lo_c; dc <= span.hi_c;) {
        if (dc + 8 <= span.hi_c + 1 && load8(row + dc) == 0) {
          dc += 8;
          continue;
        }
        if (!row[dc]) {
          ++dc;
          continue;
        }
        const int from = dc;
        while (dc + 8 <= span.hi_c + 1 && load8(row + dc) == 0x0101010101010101ull) dc += 8;
        while (dc <= span.hi_c && row[dc]) ++dc;
        runs.push_back({static_cast<std::int16_t>(from), static_cast<std::int16_t>(dr), static_cast<std::int16_t>(dc - from)});
      }
    }
    return runs;
  };
  // The runs, every kScreenRows-th row first (the screening sample, spread over the whole body at
  // any rotation), then the other rows phase by phase, cut into blocks; `add` takes each block's
  // cells (-1: an unused lane).
  const auto blocksOf = [&](const std::vector<Run>& runs, int block_lanes, std::vector<Block>& blocks,
                            std::size_t& sample_blocks, std::size_t& cells, const auto& add) {
    for (int phase = 0; phase < kScreenRows; ++phase) {
      for (const Run& r : runs) {
        if (((r.dr % kScreenRows) + kScreenRows) % kScreenRows != phase) continue;
        const int end = r.dc + r.length;
        for (int k = r.dc; k < end; k += block_lanes) {
          const int lanes = std::min(block_lanes, end - k);
          blocks.push_back({static_cast<std::int16_t>(k), r.dr, static_cast<std::uint8_t>(lanes)});
          for (int i = 0; i < block_lanes; ++i)
            add(i < lanes ? static_cast<std::ptrdiff_t>(r.dr + R) * side + (k + i + R) : -1);
          out.lo_dc = std::min(out.lo_dc, k), out.hi_dc = std::max(out.hi_dc, k + block_lanes - 1);
          out.lo_dr = std::min(out.lo_dr, static_cast<int>(r.dr)), out.hi_dr = std::max(out.hi_dr, static_cast<int>(r.dr));
        }
        cells += static_cast<std::size_t>(r.length);
      }
      if (phase == 0) sample_blocks = blocks.size();
    }
  };
  // The body's runs also serve the cap bound, and with the hull's (body and ring) the ring's
  // count: its occupied cells are the hull's less the body's (the ring is the hull less the body).
  out.runs = runsOf(body);
  out.hull_runs = runsOf(near);
  std::vector<std::uint8_t> ring_cells(canvas_cells);  // the ring: near the body, not on it
  for (std::size_t i = 0; i < canvas_cells; ++i) ring_cells[i] = near[i] & (body[i] ^ 1);
  std::size_t cells = 0, unused = 0;
  std::size_t wide_lanes = 0, lanes = 0;  // the blocks' cells, used or not
  for (const Run& r : out.runs)
    wide_lanes += (static_cast<std::size_t>(r.length) + kWideLanes - 1) / kWideLanes * kWideLanes,
    lanes += (static_cast<std::size_t>(r.length) + kLanes - 1) / kLanes * kLanes;
  out.wide_h.reserve(wide_lanes), out.h.reserve(lanes), out.slice.reserve(lanes);
  blocksOf(out.runs, kWideLanes, out.wide, out.wide_screen_blocks, out.cells,
           [&](std::ptrdiff_t i) { out.wide_h.push_back(i < 0 ? 0 : heightUnits(canvas[i])); });
  if (wide16) {
    out.wide16_h.reserve(wide_lanes + out.runs.size() * kWideLanes);
    blocksOf(out.runs, kWideLanes16, out.wide16, out.wide16_screen_blocks, cells,
             [&](std::ptrdiff_t i) { out.wide16_h.push_back(i < 0 ? 0 : heightUnits(canvas[i])); });
  }
  const auto cellsBefore = [](const std::vector<Block>& blocks) {
    std::vector<std::uint32_t> before(blocks.size() + 1, 0);
    for (std::size_t i = 0; i < blocks.size(); ++i) before[i + 1] = before[i] + blocks[i].lanes;
    return before;
  };
  out.wide_cells_before = cellsBefore(out.wide);
  out.wide16_cells_before = cellsBefore(out.wide16);
  blocksOf(out.runs, kLanes, out.body, unused, cells, [&](std::ptrdiff_t i) {
    out.h.push_back(i < 0 ? 0.0f : canvas[i]);
    out.slice.push_back(i < 0 ? 0 : slice[i]);
    if (i >= 0) out.slices = std::max(out.slices, slice[i] + 1);
  });
  // The ring is counted whole once a placement passes the screen: no sample of it.
  blocksOf(runsOf(ring_cells), kWideLanes, out.wide_ring, unused,
           cells, [](std::ptrdiff_t) {});
  const int highest = out.wide_h.empty() ? 0 : *std::max_element(out.wide_h.begin(), out.wide_h.end());
  for (std::size_t k = kCapHeights.size(); k-- > 0;)
    if (highest <= kCapHeights[k]) out.cap = static_cast<int>(k);
  return out;
}

/// Relief of a placement in [0, 1], from the tops of its slices across the long axis (the
/// highest occupied cell of each slice seen well enough). A box, a bench or a rolled carpet is
/// an extrusion, with the same top in every slice; a body rises at the head, chest and hips and
/// is low at the neck and shins. The spread is a median absolute deviation, scaled to a standard
/// deviation, so that the rounded ends of a carpet or a box cut by the template do not count.
float reliefOf(const std::array<float, kMaxSlices>& top, const std::array<int, kMaxSlices>& cells,
               int slices, int min_cells) {
  std::array<float, kMaxSlices> x{}, y{};
  int used = 0;
  for (int i = 0; i < slices; ++i)
    if (cells[i] >= min_cells) x[used] = static_cast<float>(i), y[used++] = top[i];
  if (used < 3) return 0.0f;
  // Remove the linear trend, a wall seen up to the edge of the image has a sloping top. The
  // slope joins the medians of the two halves, so that one odd slice (the rounded end of a
  // carpet) does not tilt it.
  const int half = used / 2;
  const auto medianOf = [](std::array<float, kMaxSlices> v, int from, int to) {
    std::nth_element(v.begin() + from, v.begin() + (from + to) / 2, v.begin() + to);
    return v[static_cast<std::size_t>((from + to) / 2)];
  };
  const float x0 = medianOf(x, 0, half), x1 = medianOf(x, used - half, used);
  const float y0 = medianOf(y, 0, half), y1 = medianOf(y, used - half, used);
  const float slope = (y1 - y0) / std::max(1.0f, x1 - x0);
  for (int i = 0; i < used; ++i) y[i] -= y0 + slope * (x[i] - x0);
  const auto end = y.begin() + used;
  std::nth_element(y.begin(), y.begin() + used / 2, end);
  const float median = y[used / 2];
  for (auto it = y.begin(); it != end; ++it) *it = std::abs(*it - median);
  std::nth_element(y.begin(), y.begin() + used / 2, end);
  const float spread = 1.4826f * y[used / 2];
  return std::clamp((spread - kFlatRelief) / (kBodyRelief - kFlatRelief), 0.0f, 1.0f);
}

#if defined(GPPC_AVX2_KERNELS)
/// The first pass's sums over some blocks of a placement: whole units and known cells.
struct FirstPassSums {
  int units = 0, known = 0;
};

/// Sixteen 16-bit lanes, and the AVX2 helpers of firstPassAvx2().
using Wide16 = std::int16_t __attribute__((vector_size(32)));
[[gnu::target("avx2"), gnu::always_inline]] inline Wide16 loadWide16(const std::int16_t* p) {
  Wide16 v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
/// The sum of the lanes as 32-bit: pairs by madd, then the eight halves.
[[gnu::target("avx2"), gnu::always_inline]] inline int sumOfWide16(Wide16 v) {
  const __m256i pairs = _mm256_madd_epi16(reinterpret_cast<__m256i>(v), _mm256_set1_epi16(1));
  __m128i q = _mm_add_epi32(_mm256_castsi256_si128(pairs), _mm256_extracti128_si256(pairs, 1));
  q = _mm_add_epi32(q, _mm_shuffle_epi32(q, 0x4E));
  q = _mm_add_epi32(q, _mm_shuffle_epi32(q, 0xB1));
  return _mm_cvtsi128_si32(q);
}

/// The first pass of placementScoreAt() over blocks [from, to) of kWideLanes16 cells (a
/// Rotated's wide16, their expected heights at expected + kWideLanes16 * i), for a placement
/// inside its level: cell (dc, dr) of the placement at offset dr * stride + dc from top,
/// evidence and known. Sixteen cells at a time with AVX2, chosen at run time (avx2Available()),
/// in whole units like the eight at a time of placementScoreAt(): the same sums exactly. Only
/// this function is compiled for AVX2, and it calls nothing but intrinsics and inline code.
[[gnu::target("avx2")]] FirstPassSums firstPassAvx2(const Block* blocks, const std::int16_t* expected,
                                                   std::size_t from, std::size_t to, const std::int16_t* top,
                                                   const std::int16_t* evidence, const std::int16_t* known,
                                                   std::ptrdiff_t stride) {
  using W = Wide16;
  static constexpr std::int16_t kUsed[kWideLanes16 + 1][kWideLanes16] = {
      {0},
      {-1},
      {-1, -1},
      {-1, -1, -1},
      {-1, -1, -1, -1},
      {-1, -1, -1, -1, -1},
      {-1, -1, -1, -1, -1, -1},
      {-1, -1, -1, -1, -1, -1, -1},
      {-1, -1, -1, -1, -1, -1, -1, -1},
      {-1, -1, -1, -1, -1, -1, -1, -1, -1},
      {-1, -1, -1, -1, -1, -1, -1, -1, -1, -1},
      {-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1},
      {-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1},
      {-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1},
      {-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1},
      {-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1},
      {-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1}};
  const W credit_units = W{} + static_cast<std::int16_t>(kCreditUnits);
  FirstPassSums sums;
  for (std::size_t i = from; i < to;) {
    W sum{}, seen{};
    for (const std::size_t end = i + kFlushBlocks < to ? i + kFlushBlocks : to; i < end; ++i) {
      const Block& b = blocks[i];
      const std::ptrdiff_t at = static_cast<std::ptrdiff_t>(b.dr) * stride + b.dc;
      const W used = loadWide16(kUsed[b.lanes]);
      const W d = loadWide16(top + at) - loadWide16(expected + kWideLanes16 * i);
      const W off = d > -d ? d : -d;
      const W credit = credit_units - off;
      sum += used & (loadWide16(evidence + at) + (credit > 0 ? credit : W{}));
      seen += used & loadWide16(known + at);
    }
    sums.units += sumOfWide16(sum), sums.known += sumOfWide16(seen);
  }
  return sums;
}
#endif

/// A rotation's runs (Rotated::runs, then Rotated::hull_runs) as the entries of a level's
/// bound_prefix they read, relative to a placement's own entry: each run's first entry and the
/// one past its end, in bytes (so that a read needs no scaling of its index). Worked out once
/// per rotation and level, at the first placement that needs them, and read at every other: a
/// search places a rotation at dozens of positions, and the runs' offsets were half of the work
/// of a placement that passed the screen.
struct RunEntries {
  const Rotated* rotated = nullptr;  // whose (none yet)
  std::ptrdiff_t entries = 0;        // for a level whose rows have this many entries
  std::vector<std::ptrdiff_t> at;    // first and past-the-end entry of each run [bytes]
  std::size_t body = 0;              // runs of the body; the hull's follow

  void update(const Rotated& t, std::ptrdiff_t row_entries) {
    if (rotated == &t && entries == row_entries) return;
    rotated = &t, entries = row_entries, body = t.runs.size();
    at.resize(2 * (t.runs.size() + t.hull_runs.size()));
    std::ptrdiff_t* out = at.data();
    constexpr auto kBytes = static_cast<std::ptrdiff_t>(sizeof(PrefixLanes));
    for (const std::vector<Run>* runs : {&t.runs, &t.hull_runs})
      for (const Run& r : *runs) {
        const std::ptrdiff_t o = static_cast<std::ptrdiff_t>(r.dr) * row_entries + r.dc;
        *out++ = o * kBytes, *out++ = (o + r.length) * kBytes;
      }
  }
};

/// Score of a placement; returns a negative value as soon as the score is sure to stay
/// below `prune_below`.
///
/// Body cells seen occupied earn up to 1 (kOccupiedBase, plus kHeightWeight where the height
/// agrees with the template's), seen free cost kFreePenalty (kNearFreePenalty next to an
/// occupied cell: a limb a little off the template), occupied ring cells cost kRingPenalty.
/// Unknown cells (hidden, out of view, dark clothing) are no evidence either way: the sum S over
/// the K known body cells of |B| is normalised by sqrt(|B| * max(K, kMinKnown |B|)), so a body
/// seen in full scores S/|B| and one seen by half is not capped at half the score. Unknown cells
/// in the shadow of a low obstacle (kOccluded, with MatchConfig::occluded_credit > 0) earn that
/// credit without counting as known: a body's far half, hidden behind its near half, then
/// supports a whole-body template instead of pulling the best one onto the near half.
///
/// That is multiplied by a shape factor 0.1 + 0.1 * max(0, r) + 0.8 * relief, with r the
/// correlation of observed and template heights over the occupied body cells and the relief of
/// reliefOf(). Real bodies (flatter than the template, in poses between the bank's) correlate
/// weakly with any one template but still have relief; body-sized boxes, carpets and benches do
/// not (kProfileWeight and kReliefWeight were chosen with `gppc eval` on seed 5000 and the
/// real-fallen-dev clouds).
///
/// Pruning is exact: with `rem` body cells left, boundOf() bounds the final score over every way
/// the rest could turn out (see there), less the ring's penalty once counted, and the factor is
/// at most 1. (The screen is not exact: see kCoarseScreen.) With kReference, the first pass is
/// worked out cell by cell in floating point, without pruning: the oracle of the fast one.
template <bool kInside, bool kReference = false>
float placementScoreAt(const LevelMap& m, const Rotated& t, int col, int row, float prune_below,
                       float screen_below, RunEntries& run_entries) {
  const float n = static_cast<float>(t.cells);
  // The normaliser of a sum over `known` known body cells (see above).
  const float min_known = kMinKnown * n;
  const auto normFor = [n, min_known](float known) { return std::sqrt(n * std::max(known, min_known)); };
  // What the first pass's units give an occluded cell (see LevelMap::pack()).
  const float occluded_credit = static_cast<float>(scoreUnits(m.occluded_credit)) / kScoreUnits;
  // The highest final score with `rem` cells left, x of them occupied (each earns at most 1) and
  // the rest occluded (each earns occluded_credit and is not known). On [0, x_j], where the
  // normaliser is floored, the score grows with x; beyond, it first falls then rises: the
  // maximum is at x = 0, x_j or rem.
  const auto boundOf = [&](float s, float kn, float rem) {
    const auto at = [&](float x) { return (s + x + occluded_credit * (rem - x)) / normFor(kn + x); };
    return std::max({at(0.0f), at(std::clamp(min_known - kn, 0.0f, rem)), at(rem)});
  };
  // Whether sum / normFor(known) < bar, without the root and the division when bar > 0 (the
  // checks between chunks are a good part of the work of a placement pruned late).
  const auto below = [&](float sum, float known, float bar) {
    if (!(bar > 0.0f)) return sum / normFor(known) < bar;
    return sum <= 0.0f || sum * sum < bar * bar * n * std::max(known, min_known);
  };
  // boundOf(s, kn, rem) < bar.
  const auto boundBelow = [&](float s, float kn, float rem, float bar) {
    if (!(bar > 0.0f)) return boundOf(s, kn, rem) < bar;
    const auto at = [&](float x) { return below(s + x + occluded_credit * (rem - x), kn + x, bar); };
    return at(0.0f) && at(std::clamp(min_known - kn, 0.0f, rem)) && at(rem);
  };
  // A block's cells of one of the level's arrays: four floats (Lanes) or eight int16s
  // (WideLanes), as the array holds. Inside the grid (the placement's bounding box checked once
  // by the caller) they are read without bounds checks; outside, a cell off the grid reads `off`
  // (unknown).
  const std::ptrdiff_t origin = m.at(col, row);
  const auto cellsOf = [&](const auto& a, const Block& b, auto off) {
    using T = typename std::decay_t<decltype(a)>::value_type;
    using V = std::conditional_t<std::is_same_v<T, float>, Lanes, WideLanes>;
    if constexpr (kInside) {
      const T* p = a.data() + origin + static_cast<std::ptrdiff_t>(b.dr) * m.stride + b.dc;
      if constexpr (std::is_same_v<T, float>) return loadLanes(p);
      else return loadWide(p);
    } else {
      V v{};
      for (int i = 0; i < static_cast<int>(sizeof(V) / sizeof(T)); ++i) {
        const int x = col + b.dc + i, y = row + b.dr;
        v[i] = m.contains(x, y) ? a[static_cast<std::size_t>(m.at(x, y))] : static_cast<T>(off);
      }
      return v;
    }
  };
  // Lane masks of a block, by the number of template cells it holds.
  static constexpr Lanes kUsed[kLanes + 1] = {{0, 0, 0, 0}, {1, 0, 0, 0}, {1, 1, 0, 0}, {1, 1, 1, 0}, {1, 1, 1, 1}};
  static constexpr WideLanes kUsedWide[kWideLanes + 1] = {
      {0, 0, 0, 0, 0, 0, 0, 0},         {-1, 0, 0, 0, 0, 0, 0, 0},        {-1, -1, 0, 0, 0, 0, 0, 0},
      {-1, -1, -1, 0, 0, 0, 0, 0},      {-1, -1, -1, -1, 0, 0, 0, 0},     {-1, -1, -1, -1, -1, 0, 0, 0},
      {-1, -1, -1, -1, -1, -1, 0, 0},   {-1, -1, -1, -1, -1, -1, -1, 0},  {-1, -1, -1, -1, -1, -1, -1, -1}};
  // Occupied ring cells cost kRingPenalty each, whatever the body cells turn out to be: once a
  // placement passes the screen, they are counted and the bound subtracts their cost. A
  // placement off a body's axis has parts of the body in its ring, and is pruned there and then.
  // (The whole ring at once: a sample of it there and the rest at the end pruned later, and was
  // no faster.) A ring has fewer than 2^15 cells, so one lane's count cannot overflow.
  const auto ringPenalty = [&] {
    WideLanes occupied[2] = {};
    const std::size_t blocks = t.wide_ring.size();
    std::size_t i = 0;
    for (; i + 2 <= blocks; i += 2)
      for (std::size_t k = 0; k < 2; ++k)
        occupied[k] += kUsedWide[t.wide_ring[i + k].lanes] & cellsOf(m.occupied_wide, t.wide_ring[i + k], 0);
    if (i < blocks) occupied[0] += kUsedWide[t.wide_ring[i].lanes] & cellsOf(m.occupied_wide, t.wide_ring[i], 0);
    return kRingPenalty * static_cast<float>(sumOfWide(occupied[0] + occupied[1]));
  };
  float sum = 0.0f, norm = 1.0f;
  if constexpr (kReference) {
    // The oracle of the first pass: cell by cell from the cell states, heights in metres.
    float known = 0.0f;
    for (std::size_t i = 0; i < t.body.size(); ++i)
      for (int k = 0; k < t.body[i].lanes; ++k) {
        const int x = col + t.body[i].dc + k, y = row + t.body[i].dr;
        const std::size_t j = static_cast<std::size_t>(y - m.y0) * m.cols + (x - m.x0);
        const std::uint8_t st = m.contains(x, y) ? m.state[j] : std::uint8_t{kUnknown};
        const float expected = t.h[kLanes * i + static_cast<std::size_t>(k)];
        if (st == kOccupied)
          sum += kOccupiedBase + kHeightWeight * std::max(0.0f, 1.0f - std::abs(m.height[j] - expected) / kHeightTolerance);
        sum += st == kFree ? -kFreePenalty : st == kNearFree ? -kNearFreePenalty : st == kOccluded ? m.occluded_credit : 0.0f;
        known += st == kOccupied || st == kFree || st == kNearFree;
      }
    for (const Block& b : t.wide_ring)
      for (int k = 0; k < b.lanes; ++k) {
        const int x = col + b.dc + k, y = row + b.dr;
        if (m.contains(x, y) && m.state[static_cast<std::size_t>(y - m.y0) * m.cols + (x - m.x0)] == kOccupied)
          sum -= kRingPenalty;
      }
    norm = normFor(known);
  } else {
    // 1. The sum and the known cells, eight cells at a time in whole units (kScoreUnits) and
    //    branch-free: a cell's evidence by state is laid out, and a cell that is not occupied has
    //    a height that earns no credit. Checked between chunks of blocks: the screen after the
    //    sample, then the ring's cost and the cap bound, then the bound every 256 cells (every
    //    64, before the cap bound, cost more than the placements it pruned sooner: counted
    //    instructions of matching, office1 1.70 -> 1.61 G, paper16 and LiDAR 1-2 % fewer).
    const WideLanes credit_units = WideLanes{} + static_cast<std::int16_t>(kCreditUnits);
    // Sixteen cells a block with AVX2 (inside the level only: off it the reads are checked
    // cell by cell), else eight; the same cells in the same rows, the screen's first.
#if defined(GPPC_AVX2_KERNELS)
    const bool avx2 = kInside && m.avx2;
#else
    constexpr bool avx2 = false;
#endif
    const Block* blocks = avx2 ? t.wide16.data() : t.wide.data();
    const std::int16_t* expected = avx2 ? t.wide16_h.data() : t.wide_h.data();
    const std::size_t screen_blocks = avx2 ? t.wide16_screen_blocks : t.wide_screen_blocks;
    const std::size_t total = avx2 ? t.wide16.size() : t.wide.size();
    // The body cells of the blocks summed so far, by their count: not counted block by block.
    const std::uint32_t* cells_before = avx2 ? t.wide16_cells_before.data() : t.wide_cells_before.data();
    const std::size_t chunk = 256 / (avx2 ? kWideLanes16 : kWideLanes);
    float ring = 0.0f;
    bool ring_counted = false;
    const bool screening = screen_below > 0.0f;
    int sum_units = 0, known_cells = 0, done = 0;  // over the body cells summed so far
    for (std::size_t i = 0; i < total;) {
      const bool sample_now = screening && i < screen_blocks;
      const std::size_t stop = sample_now ? screen_blocks : std::min(total, i + chunk);
#if defined(GPPC_AVX2_KERNELS)
      if (avx2) {
        const FirstPassSums p = firstPassAvx2(blocks, expected, i, stop, m.top_units.data() + origin,
                                              m.evidence.data() + origin, m.known.data() + origin, m.stride);
        sum_units += p.units, known_cells += p.known, i = stop;
      }
#endif
      while (i < stop) {
        WideLanes sum_lanes{}, known_lanes{};
        for (const std::size_t end = std::min(stop, i + kFlushBlocks); i < end; ++i) {
          const Block& b = blocks[i];
          const WideLanes used = kUsedWide[b.lanes];
          const WideLanes d = cellsOf(m.top_units, b, kNoHeightUnits) - loadWide(expected + kWideLanes * i);
          const WideLanes credit = maxOf(credit_units - maxOf(d, -d), WideLanes{});
          sum_lanes += used & (cellsOf(m.evidence, b, 0) + credit);
          known_lanes += used & cellsOf(m.known, b, 0);
        }
        sum_units += sumOfWide(sum_lanes), known_cells += sumOfWide(known_lanes);
      }
      done = static_cast<int>(cells_before[stop]);
      const float so_far = static_cast<float>(sum_units) / kScoreUnits, known = static_cast<float>(known_cells);
      if (sample_now) {
        // The sample's score, as if the rest of the body looked the same.
        const float f = n / static_cast<float>(done);
        if (below(f * so_far, f * known, screen_below)) return -1.0f;
      }
      const bool ring_now = !ring_counted;  // the first check: the screen is passed
      // With the level's prefix sums, the body's runs give the cap bound's sums and the ring's
      // count with the hull's runs, two reads a run (exact: see LevelMap::bound_prefix);
      // without, the ring's blocks are read.
      bool by_runs = false;
      PrefixLanes body_sums{};
      if constexpr (kInside) {
        if (ring_now && !m.bound_prefix.empty()) {
          by_runs = true;
          run_entries.update(t, m.stride + 1);
          const char* sums = reinterpret_cast<const char*>(m.bound_prefix.data() + m.prefixAt(col, row));
          const auto entry = [sums](std::ptrdiff_t bytes) { return *reinterpret_cast<const PrefixLanes*>(sums + bytes); };
          // Four runs a step, in two sums: the loop's own instructions were a third of it at one
          // run a step. (The sums wrap, so their order does not matter.)
          const auto sumOf = [&entry](const std::ptrdiff_t* at, const std::ptrdiff_t* end) {
            PrefixLanes first{}, second{};
            for (; end - at >= 8; at += 8) {
              first += (entry(at[1]) - entry(at[0])) + (entry(at[5]) - entry(at[4]));
              second += (entry(at[3]) - entry(at[2])) + (entry(at[7]) - entry(at[6]));
            }
            for (; at != end; at += 2) first += entry(at[1]) - entry(at[0]);
            return first + second;
          };
          const std::ptrdiff_t* at = run_entries.at.data();
          const std::ptrdiff_t* hull = at + 2 * run_entries.body;
          body_sums = sumOf(at, hull);
          const int ring_cells = occupiedOf(sumOf(hull, at + run_entries.at.size())) - occupiedOf(body_sums);
          ring = kRingPenalty * static_cast<float>(ring_cells), ring_counted = true;
        }
      }
      if (ring_now && !by_runs) ring = ringPenalty(), ring_counted = true;
      if (boundBelow(so_far - ring, known, n - static_cast<float>(done), prune_below)) return -1.0f;
      // The cap bound, once the screen is passed: the most the whole body can earn against the
      // known cells it has. It prunes where the grid is occupied but too high for the template
      // (furniture).
      if (by_runs && t.cap >= 0 && prune_below > 0.0f &&
          below(static_cast<float>(static_cast<std::int32_t>(body_sums[t.cap])) / kScoreUnits - ring,
                static_cast<float>(knownOf(body_sums)), prune_below))
        return -1.0f;
    }
    if (!ring_counted) ring = ringPenalty();
    sum = static_cast<float>(sum_units) / kScoreUnits - ring;
    norm = normFor(static_cast<float>(known_cells));
  }
  if (prune_below > 0.0f && sum < prune_below * norm) return -1.0f;
  if (sum <= 0.0f) return 0.0f;
  // 2. The shape factor, from the occupied cells (a second pass: most placements do not get
  //    this far), four cells at a time: a cell that is not occupied has weight 0 and adds
  //    nothing (its top, kNoHeight, is weighted to 0 too), so there is no branch per cell.
  Lanes sh{}, sH{}, shh{}, sHH{}, shH{}, weight_sum{};
  std::array<float, kMaxSlices> slice_top{};
  std::array<float, kMaxSlices> slice_weight{};
  for (std::size_t i = 0; i < t.body.size(); ++i) {
    const Block& b = t.body[i];
    const Lanes w = kUsed[b.lanes] * cellsOf(m.occupied, b, 0.0f);
    const Lanes h = w * cellsOf(m.top, b, kNoHeight);
    const Lanes bh = w * loadLanes(t.h.data() + kLanes * i);
    sh += bh, sH += h, shh += bh * bh, sHH += h * h, shH += bh * h, weight_sum += w;
    const std::uint8_t* slice = t.slice.data() + kLanes * i;
    for (int j = 0; j < kLanes; ++j) {
      slice_top[slice[j]] = std::max(slice_top[slice[j]], h[j]);
      slice_weight[slice[j]] += w[j];
    }
  }
  std::array<int, kMaxSlices> slice_cells{};
  for (int k = 0; k < kMaxSlices; ++k) slice_cells[k] = static_cast<int>(slice_weight[k]);
  const int occupied = static_cast<int>(sumOfLanes(weight_sum));
  if (occupied < 3) return 0.0f;
  const double o = occupied;
  const double Sh = sumOfLanes(sh), SH = sumOfLanes(sH);
  const double cov = sumOfLanes(shH) / o - (Sh / o) * (SH / o);
  const double var_h = sumOfLanes(shh) / o - (Sh / o) * (Sh / o);
  const double var_H = sumOfLanes(sHH) / o - (SH / o) * (SH / o);
  // Noise-level height variation (a flat top) carries no profile: 1 cm floor on the spread.
  const double r = cov / std::sqrt(std::max(var_h, 1e-4) * std::max(var_H, 1e-4));
  const float profile = static_cast<float>(std::clamp(r, 0.0, 1.0));
  const float relief = reliefOf(slice_top, slice_cells, t.slices, t.slice_min_cells);
  const float factor = (1.0f - kProfileWeight - kReliefWeight) + kProfileWeight * profile + kReliefWeight * relief;
  return factor * sum / norm;
}

/// placementScoreAt() inside the level or not; `run_entries` keeps the runs' entries from one
/// placement of a rotation to the next (see RunEntries).
float placementScore(const LevelMap& m, const Rotated& t, int col, int row, float prune_below,
                     float screen_below, RunEntries& run_entries) {
  const bool inside = col + t.lo_dc >= m.x0 - m.pad.left && row + t.lo_dr >= m.y0 - m.pad.top &&
                      col + t.hi_dc < m.x0 + m.cols + m.pad.right && row + t.hi_dr < m.y0 + m.rows + m.pad.bottom;
  return inside ? placementScoreAt<true>(m, t, col, row, prune_below, screen_below, run_entries)
                : placementScoreAt<false>(m, t, col, row, prune_below, screen_below, run_entries);
}

float placementScore(const LevelMap& m, const Rotated& t, int col, int row, float prune_below,
                     float screen_below = -1.0f) {
  RunEntries run_entries;
  return placementScore(m, t, col, row, prune_below, screen_below, run_entries);
}

/// Box min filter: the complement of the dilated complement.
void erodeInto(const std::vector<std::uint8_t>& in, int cols, int rows, int r, std::vector<std::uint8_t>& out) {
  std::vector<std::uint8_t>& inv = scratch().inv;
  inv.resize(in.size());
  const auto complement = [](const std::uint8_t* from, std::uint8_t* to, std::size_t n) {
    std::size_t i = 0;
    for (; i + kByteLanes <= n; i += kByteLanes) storeBytes(to + i, nonZero(loadBytes(from + i)) ^ 1);
    for (; i < n; ++i) to[i] = from[i] ? 0 : 1;
  };
  complement(in.data(), inv.data(), in.size());
  dilateBox(inv, cols, rows, r, out);
  complement(out.data(), out.data(), out.size());
}

/// Free cells within r cells of an occupied one become kNearFree.
void markNearFree(LevelMap& m, int r) {
  std::vector<std::uint8_t>& occ = scratch().occ;
  std::vector<std::uint8_t>& near = scratch().near;
  const std::size_t n = m.state.size();
  std::uint8_t* st = m.state.data();
  occ.resize(n);
  std::size_t i = 0;
  for (; i + kByteLanes <= n; i += kByteLanes)
    storeBytes(occ.data() + i, onesWhereEqual(loadBytes(st + i), kOccupied));
  for (; i < n; ++i) occ[i] = st[i] == kOccupied;
  dilateBox(occ, m.cols, m.rows, r, near);
  static_assert(kNearFree == kFree + 1);
  for (i = 0; i + kByteLanes <= n; i += kByteLanes) {
    const Bytes s = loadBytes(st + i);
    storeBytes(st + i, s + (onesWhereEqual(s, kFree) & loadBytes(near.data() + i)));  // near is 0 or 1
  }
  for (; i < n; ++i)
    if (st[i] == kFree && near[i]) st[i] = kNearFree;
}

/// Unknown cells in the shadow of a low occupied one, seen from the sensor (its foot is the
/// plane origin), become kOccluded: an obstacle of height h at distance d from a sensor at
/// height H hides the floor from d to d H / (H - h). A body seen from one side hides its own
/// far half so; taller things (chair seats, table tops) are not the near half of a lying body
/// and cast no such shadow.
void markOccluded(LevelMap& m, const GridMap& g) {
  const float H = g.sensor_height;
  if (!(H > 0.05f)) return;
  const Eigen::Vector2f foot = g.toCell(Eigen::Vector2f::Zero());
  const float cell = g.cell_size;
  // In grid coordinates, whatever the window: the cells a ray marks do not depend on it.
  // Cells hold kUnknown, kOccupied, kFree and the kOccluded marked so far: only kOccupied has
  // bit 0 set, so eight cells without it are passed over at once.
  static_assert((kUnknown & 1) == 0 && (kOccupied & 1) == 1 && (kFree & 1) == 0 && (kOccluded & 1) == 0);
  constexpr std::uint64_t kBit0 = 0x0101010101010101ULL;
  const detail::CellRect level{m.x0, m.y0, m.x0 + m.cols, m.y0 + m.rows};  // a ray stops at its edge
  // By value in the rays' marks: after a byte store the compiler would load them again.
  std::uint8_t* const state = m.state.data();
  for (int y = m.y0; y < m.y0 + m.rows; ++y)
    for (int x = m.x0; x < m.x0 + m.cols; ++x) {
      const std::size_t i = static_cast<std::size_t>(y - m.y0) * m.cols + (x - m.x0);
      if (x + 8 <= m.x0 + m.cols && (load8(m.state.data() + i) & kBit0) == 0) {
        x += 7;
        continue;
      }
      if (m.state[i] != kOccupied) continue;
      const Eigen::Vector2f ray = Eigen::Vector2f(x, y) - foot;
      const float d = ray.norm() * cell;
      if (d < 1e-3f) continue;
      const float h = m.height[i];
      if (h > kShadowTop || h >= H - 0.05f) continue;
      const float length = std::min(kMaxShadow, d * h / (H - h));
      const Eigen::Vector2f dir = ray.normalized();
      const int steps = static_cast<int>(length / cell);
      detail::forEachRayCell(x, y, dir.x(), dir.y(), steps, level, [state, x0 = m.x0, y0 = m.y0, cols = m.cols](int px, int py) {
        std::uint8_t& st = state[static_cast<std::size_t>(py - y0) * cols + (px - x0)];
        if (st == kUnknown) st = kOccluded;
      });
    }
}

/// A rectangle of grid cells, [x0, x1) x [y0, y1).
struct Window {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  [[nodiscard]] int cols() const { return x1 - x0; }
  [[nodiscard]] int rows() const { return y1 - y0; }
  /// Grown by `by` cells on every side, within the grid.
  [[nodiscard]] Window grown(int by, const GridMap& g) const { return grownWithin(by, {0, 0, g.cols, g.rows}); }
  /// Grown by `by` cells on every side, within `bounds` (empty, x1 = x0 or y1 = y0, if it
  /// falls outside them).
  [[nodiscard]] Window grownWithin(int by, const Window& bounds) const {
    Window w{std::max(bounds.x0, x0 - by), std::max(bounds.y0, y0 - by), std::min(bounds.x1, x1 + by),
             std::min(bounds.y1, y1 + by)};
    w.x1 = std::max(w.x1, w.x0), w.y1 = std::max(w.y1, w.y0);
    return w;
  }
  [[nodiscard]] bool empty() const { return x0 >= x1 || y0 >= y1; }
  /// No cell: what include() starts from.
  static Window none() {
    return {std::numeric_limits<int>::max(), std::numeric_limits<int>::max(), std::numeric_limits<int>::min(),
            std::numeric_limits<int>::min()};
  }
  /// Grown to hold o as well.
  void include(const Window& o) {
    x0 = std::min(x0, o.x0), y0 = std::min(y0, o.y0), x1 = std::max(x1, o.x1), y1 = std::max(y1, o.y1);
  }
};

/// Cells of the window w of a grid's byte layer, row by row.
void cropInto(const std::vector<std::uint8_t>& layer, const GridMap& g, const Window& w, std::vector<std::uint8_t>& out) {
  out.resize(static_cast<std::size_t>(w.cols()) * w.rows());
  for (int y = w.y0; y < w.y1; ++y)
    std::copy_n(layer.begin() + static_cast<std::ptrdiff_t>(g.index(w.x0, y)), w.cols(),
                out.begin() + static_cast<std::ptrdiff_t>(y - w.y0) * w.cols());
}

/// The cells whose obstacles can cast a shadow into w: a shadow runs away from the sensor's
/// foot for at most kMaxShadow, so w grown toward the foot by that much (no farther than the
/// foot), and by `halo` cells on every side.
Window shadowWindow(const Window& w, const GridMap& g, int halo) {
  const Eigen::Vector2f foot = g.toCell(Eigen::Vector2f::Zero());
  const float reach = std::ceil(kMaxShadow / g.cell_size);
  // Toward the foot on one axis: the obstacle lies between the foot and the window.
  const auto toward = [reach](float foot_at, int lo, int hi, int& grown_lo, int& grown_hi) {
    grown_lo = lo, grown_hi = hi;
    if (foot_at < static_cast<float>(lo))
      grown_lo = lo - static_cast<int>(std::min(reach, std::ceil(static_cast<float>(lo) - foot_at)));
    if (foot_at > static_cast<float>(hi))
      grown_hi = hi + static_cast<int>(std::min(reach, std::ceil(foot_at - static_cast<float>(hi))));
  };
  Window out;
  toward(foot.x(), w.x0, w.x1, out.x0, out.x1);
  toward(foot.y(), w.y0, w.y1, out.y0, out.y1);
  return out.grown(halo, g);
}

/// Throws InvalidArgument unless the n heights h of row y from column x0 are all finite: a
/// grid built by hand with an infinite or NaN height would give NaN scores, or a closed cell an
/// infinite height. Four at a time (x * 0 is 0 for a finite x, NaN otherwise), so that the
/// check costs little beside the copy.
void throwUnlessFinite(const float* h, int n, int x0, int y) {
  Lanes acc{};
  int x = 0;
  for (; x + kLanes <= n; x += kLanes) acc += loadLanes(h + x) * 0.0f;
  float rest = sumOfLanes(acc);
  for (; x < n; ++x) rest += h[x] * 0.0f;
  if (rest == 0.0f) return;
  const float* bad = std::find_if(h, h + n, [](float v) { return !std::isfinite(v); });
  throw InvalidArgument(fmt::format("grid height {} m in cell ({}, {}) is not finite", *bad, x0 + (bad - h), y));
}

/// A level's states and heights down to the window `to`, within its own, in place (each row moves
/// to an earlier place, and the buffers keep their pages from frame to frame).
void cropLevel(LevelMap& m, const Window& to) {
  for (int y = to.y0; y < to.y1; ++y) {
    const std::size_t from = static_cast<std::size_t>(y - m.y0) * m.cols + (to.x0 - m.x0);
    const std::size_t at = static_cast<std::size_t>(y - to.y0) * to.cols();
    if (from == at) continue;
    std::copy_n(m.state.begin() + static_cast<std::ptrdiff_t>(from), to.cols(), m.state.begin() + static_cast<std::ptrdiff_t>(at));
    std::copy_n(m.height.begin() + static_cast<std::ptrdiff_t>(from), to.cols(), m.height.begin() + static_cast<std::ptrdiff_t>(at));
  }
  m.state.resize(static_cast<std::size_t>(to.cols()) * to.rows());
  m.height.resize(m.state.size());
  m.x0 = to.x0, m.y0 = to.y0, m.cols = to.cols(), m.rows = to.rows();
}

/// The cell states and heights of the full-resolution level over the window w: occupancy closed
/// over gaps of kClose cells (sparse sensor rows), the filled cells taking the highest
/// neighbouring height. A cell's state depends on the grid within 2 kClose + 2 cells of it
/// (closing, near-free marking) and, where shadows earn credit, on low obstacles between it and
/// the sensor up to kMaxShadow away: those are worked out over shadowWindow(w), so that every
/// state of w is what the whole grid would give it, save for a band along w's edges that no
/// placement reaches (see matchArea()).
///
/// The level's pads (LevelMap::pack(), padsFor()) hold the cells that placements may read (not
/// clipped to the grid) that lie beyond w, and kReadLanes more, a block's unused lanes. Pads of
/// the farthest reach on every side made the fine level of a VGA frame 134,000 cells for a
/// window of 28,000, and filling them cost more than most placements.
void fineStates(const GridMap& g, float occluded_credit, const Window& w, LevelMap& m) {
  const Window ws = occluded_credit > 0.0f ? shadowWindow(w, g, 2 * kClose + 4) : w;
  Scratch& s = scratch();
  cropInto(g.occupied, g, ws, s.crop);
  dilateBox(s.crop, ws.cols(), ws.rows(), kClose, s.dilated);
  erodeInto(s.dilated, ws.cols(), ws.rows(), kClose, s.closed);
  const std::vector<std::uint8_t>& closed = s.closed;
  m.x0 = ws.x0, m.y0 = ws.y0, m.cols = ws.cols(), m.rows = ws.rows();
  m.state.resize(closed.size());
  m.height.resize(closed.size());
  // A cell the closing filled takes the highest height around it.
  const auto fill = [&](int x, int y) {
    float h = 0.0f;
    for (int dy = -kClose; dy <= kClose; ++dy)
      for (int dx = -kClose; dx <= kClose; ++dx)
        if (g.contains(x + dx, y + dy)) h = std::max(h, g.max_height[g.index(x + dx, y + dy)]);
    return h;
  };
  const int n = ws.cols();
  for (int y = ws.y0; y < ws.y1; ++y) {
    const std::size_t i0 = g.index(ws.x0, y), j0 = static_cast<std::size_t>(y - ws.y0) * n;
    const std::uint8_t* c = closed.data() + j0;
    const std::uint8_t* o = g.occupied.data() + i0;
    const std::uint8_t* f = g.free.data() + i0;
    std::uint8_t* st = m.state.data() + j0;
    float* h = m.height.data() + j0;
    std::copy_n(g.max_height.data() + i0, n, h);
    throwUnlessFinite(h, n, ws.x0, y);
    // Occupied where closed or occupied, else free where seen free, else unknown; sixteen
    // cells at a time, the filled ones (closed, not occupied) one by one.
    int x = 0;
    for (; x + kByteLanes <= n; x += kByteLanes) {
      const Bytes closed_here = nonZero(loadBytes(c + x)), occupied_here = nonZero(loadBytes(o + x));
      const Bytes occ = closed_here | occupied_here, free_here = nonZero(loadBytes(f + x)) & (occ ^ 1);
      static_assert(kOccupied == 1 && kFree == 2 && kUnknown == 0);
      storeBytes(st + x, occ | (free_here + free_here));
      const Bytes filled = closed_here & (occupied_here ^ 1);
      if (!anyLane(filled)) continue;
      for (int k = 0; k < kByteLanes; ++k)
        if (filled[k]) h[x + k] = fill(ws.x0 + x + k, y);
    }
    for (; x < n; ++x) {
      st[x] = c[x] || o[x] ? kOccupied : (f[x] ? kFree : kUnknown);
      if (c[x] && !o[x]) h[x] = fill(ws.x0 + x, y);
    }
  }
  m.occluded_credit = occluded_credit;
  if (occluded_credit > 0.0f) {
    markOccluded(m, g);
    cropLevel(m, w);
  }
}

/// The reach of the full-resolution level's near-free marking [cells]: kNear.
int nearCells(float cell) { return std::max(1, static_cast<int>(std::lround(kNear / cell))); }

/// The pads of a level over the window w whose placements read the cells of `read`: the cells
/// of read beyond w (off the grid: see fineLevel()), and kReadLanes more, a block's unused lanes.
Pads padsFor(const Window& w, const Window& read) {
  const auto beyond = [](int by) { return kReadLanes + std::max(0, by); };
  return {beyond(w.x0 - read.x0), beyond(w.y0 - read.y0), beyond(read.x1 - w.x1), beyond(read.y1 - w.y1)};
}

/// The rest of the full-resolution level over its window, given its cell states (fineStates()):
/// free cells near occupied ones marked, and the arrays of the placements laid out with `pads`.
void finishFineLevel(LevelMap& m, const GridMap& g, const Pads& pads) {
  markNearFree(m, nearCells(g.cell_size));
  m.pack(pads);
}

/// Full-resolution level over the window w, for placements that read the cells of `read` (see
/// fineStates() and padsFor()).
void fineLevel(const GridMap& g, float occluded_credit, const Window& w, const Window& read, LevelMap& m) {
  fineStates(g, occluded_credit, w, m);
  finishFineLevel(m, g, padsFor(w, read));
}

/// Half resolution: a cell is occupied when any of its four is, free when none is occupied
/// and at least two are free; its pads half those of the fine level (`fine_pads`), and one
/// more. Without `vectorized`, cell by cell only: the oracle of the eight at a time
/// (referenceScoreAt() builds its half-resolution level so).
void coarseLevel(const LevelMap& f, const Pads& fine_pads, LevelMap& m, bool vectorized = true) {
  const Pads pads{fine_pads.left / 2 + 1, fine_pads.top / 2 + 1, fine_pads.right / 2 + 1, fine_pads.bottom / 2 + 1};
  // The fine window starts on an even cell (matchArea()), so coarse cell X covers fine cells
  // 2X and 2X + 1 as on the whole grid.
  m.x0 = f.x0 / 2, m.y0 = f.y0 / 2;
  m.cols = (f.cols + 1) / 2, m.rows = (f.rows + 1) / 2;
  m.state.resize(static_cast<std::size_t>(m.cols) * m.rows);
  m.height.resize(m.state.size());
  // Each state's count in one int: occupied in bits 0-7, free or near free in 8-15, occluded
  // in 16-23, so that a coarse cell's counts are the sum of its four cells' entries.
  constexpr std::array<int, 5> kCount = {0, 1, 1 << 8, 1 << 8, 1 << 16};
  static_assert(kUnknown == 0 && kOccupied == 1 && kFree == 2 && kNearFree == 3 && kOccluded == 4);
  // Eight coarse cells at a time where both fine rows and all sixteen fine cells are there, as
  // the scalar loop below works them out: the counts of each kind from byte flags summed in
  // pairs (a 16-bit lane holds two neighbouring fine cells), the heights' maximum in the
  // scalar's order with std::max's choice (maxOf). Callgrind, 3 frames: 128 beams 283.4 ->
  // 280.8 M instructions, paper16 140.6 -> 139.9 M.
  const auto pairSums = [](Bytes flags) {  // per 16-bit lane, its two bytes' sum
    WideLanes w;
    std::memcpy(&w, &flags, sizeof w);
    return (w & 0xFF) + ((w >> 8) & 0xFF);
  };
  const auto kinds = [&](const std::uint8_t* p, WideLanes& occ, WideLanes& fr, WideLanes& hidden) {
    const Bytes v = loadBytes(p);
    occ += pairSums(onesWhereEqual(v, kOccupied));
    fr += pairSums(onesWhereEqual(v, kFree) | onesWhereEqual(v, kNearFree));
    hidden += pairSums(onesWhereEqual(v, kOccluded));
  };
  for (int y = 0; y < m.rows; ++y) {
    // The second fine row, or none below the last one of an odd number of rows.
    const bool two_rows = 2 * y + 1 < f.rows;
    const std::uint8_t* s0 = f.state.data() + static_cast<std::size_t>(2 * y) * f.cols;
    const std::uint8_t* s1 = two_rows ? s0 + f.cols : s0;
    const float* h0 = f.height.data() + static_cast<std::size_t>(2 * y) * f.cols;
    const float* h1 = two_rows ? h0 + f.cols : h0;
    std::uint8_t* st = m.state.data() + static_cast<std::size_t>(y) * m.cols;
    float* ht = m.height.data() + static_cast<std::size_t>(y) * m.cols;
    int x = 0;
    for (; vectorized && two_rows && 2 * x + 2 * kWideLanes <= f.cols; x += kWideLanes) {
      const int fx = 2 * x;
      WideLanes occ{}, fr{}, hidden{};
      kinds(s0 + fx, occ, fr, hidden);
      kinds(s1 + fx, occ, fr, hidden);
      const auto all = [](std::uint8_t v) { return WideLanes{} + static_cast<std::int16_t>(v); };
      const WideLanes state = occ > 0 ? all(kOccupied) : fr >= 2 ? all(kFree) : hidden > 0 ? all(kOccluded) : all(kUnknown);
      const detail::HalfBytes bytes = __builtin_convertvector(state, detail::HalfBytes);
      std::memcpy(st + x, &bytes, sizeof bytes);
      for (int q = 0; q < kWideLanes; q += kLanes) {
        // Fine cells fx + 2q .. fx + 2q + 7 of each row: their even and odd ones.
        const auto evenOdd = [&](const float* h, Lanes& even, Lanes& odd) {
          const Lanes a = loadLanes(h + fx + 2 * q), b = loadLanes(h + fx + 2 * q + kLanes);
          even = __builtin_shuffle(a, b, LaneMask{0, 2, 4, 6}), odd = __builtin_shuffle(a, b, LaneMask{1, 3, 5, 7});
        };
        Lanes e0, o0, e1, o1;
        evenOdd(h0, e0, o0);
        evenOdd(h1, e1, o1);
        const Lanes h = maxOf(maxOf(maxOf(maxOf(Lanes{}, e0), o0), e1), o1);
        std::memcpy(ht + x + q, &h, sizeof h);
      }
    }
    for (; x < m.cols; ++x) {
      const int fx = 2 * x;
      const bool two_cols = fx + 1 < f.cols;
      int count = kCount[s0[fx]];
      float h = std::max(0.0f, h0[fx]);
      if (two_cols) count += kCount[s0[fx + 1]], h = std::max(h, h0[fx + 1]);
      if (two_rows) {
        count += kCount[s1[fx]], h = std::max(h, h1[fx]);
        if (two_cols) count += kCount[s1[fx + 1]], h = std::max(h, h1[fx + 1]);
      }
      const int occ = count & 0xFF, fr = count >> 8 & 0xFF, hidden = count >> 16;
      st[x] = occ ? kOccupied : (fr >= 2 ? kFree : (hidden ? kOccluded : kUnknown));
      ht[x] = h;
    }
  }
  markNearFree(m, 1);
  m.occluded_credit = f.occluded_credit;
  m.pack(pads, /*caps=*/true);
}

/// A template's best placement on the half-resolution level: its coarse score, rotation step
/// and half-resolution cell.
struct Hypothesis {
  float score;
  int t, a, col, row;
};

struct Seed {
  Eigen::Vector2f center;  // fine cell coordinates
  float axis;              // principal direction of the region [rad]
  bool elongated;
  float along, across;     // search half-extents [fine cells]
};

struct Shape {
  Eigen::Vector2f mean;
  float axis;
  float elongation;
};

Shape shapeOf(const std::vector<Eigen::Vector2f>& cells) {
  const auto [mean, cov] = detail::meanAndScatter(cells);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(cov);
  const Eigen::Vector2d major = solver.eigenvectors().col(1);
  const double ratio = std::sqrt(std::max(solver.eigenvalues()(1), 1e-9) /
                                 std::max(solver.eigenvalues()(0), 1e-9));
  return {mean.cast<float>(), static_cast<float>(std::atan2(major.y(), major.x())),
          static_cast<float>(ratio)};
}

/// Two clusters of cells by 2-means along the region's principal axis.
std::vector<std::vector<Eigen::Vector2f>> splitInTwo(const std::vector<Eigen::Vector2f>& cells) {
  const Shape s = shapeOf(cells);
  const Eigen::Vector2f axis(std::cos(s.axis), std::sin(s.axis));
  float lo = 0.0f, hi = 0.0f;
  for (const auto& c : cells) lo = std::min(lo, (c - s.mean).dot(axis)), hi = std::max(hi, (c - s.mean).dot(axis));
  Eigen::Vector2f centre[2] = {s.mean + 0.5f * lo * axis, s.mean + 0.5f * hi * axis};
  std::vector<std::vector<Eigen::Vector2f>> parts(2);
  for (int iteration = 0; iteration < 6; ++iteration) {
    parts[0].clear(), parts[1].clear();
    for (const auto& c : cells)
      parts[(c - centre[1]).squaredNorm() < (c - centre[0]).squaredNorm()].push_back(c);
    for (int k = 0; k < 2; ++k) {
      if (parts[k].empty()) return {};
      Eigen::Vector2f mean = Eigen::Vector2f::Zero();
      for (const auto& c : parts[k]) mean += c;
      centre[k] = mean / static_cast<float>(parts[k].size());
    }
  }
  return parts;
}

/// One step of the refinement around a coarse optimum: rotation and position offsets, and the
/// step's rank in raster order.
struct RefineStep {
  int da, dr, dc, order;
};

/// The half-resolution cell of fine cell coordinate x: where the search, and scoreAt() at
/// Level::kHalf, place a fine position on the coarse level.
int halfCellOf(float x) { return static_cast<int>(detail::roundHalfAway(x / 2.0f)); }

/// The refinement's steps: rotations within `angle_reach` steps of the coarse hypothesis,
/// positions within one coarse position stride, nearest first, so that the coarse optimum's
/// neighbourhood sets a high bar early and later placements are pruned against it. Ties between
/// equal scores go to the first step in raster order, as if the steps were taken in that order.
std::vector<RefineStep> refineSteps(int angle_reach) {
  const int reach = 2 * kCoarsePositionStride - 1;
  std::vector<RefineStep> out;
  for (int da = -angle_reach; da <= angle_reach; ++da)
    for (int dr = -reach; dr <= reach; ++dr)
      for (int dc = -reach; dc <= reach; ++dc) out.push_back({da, dr, dc, static_cast<int>(out.size())});
  const auto distance = [](const RefineStep& x) { return x.da * x.da * 4 + x.dr * x.dr + x.dc * x.dc; };
  std::stable_sort(out.begin(), out.end(),
                   [&](const RefineStep& x, const RefineStep& y) { return distance(x) < distance(y); });
  return out;
}

}  // namespace

struct BodyMatcher::Impl {
  TemplateBank bank;
  MatchConfig config;
  bool avx2 = false;  // sum the first pass with firstPassAvx2() (compute.avx2, and the CPU has it)
  int angles = 72;
  std::vector<float> template_axis;          // principal axis of each template [rad]
  std::vector<float> template_reach;         // farthest body cell from the centroid [cells]
  std::vector<int> template_top;             // highest expected height of a body cell [kHeightUnit]
  std::vector<std::size_t> template_least_cells;  // body cells of the rotation with the fewest
  float max_template_reach = 0.0f;
  std::vector<std::vector<Rotated>> fine;    // [template][angle]
  std::vector<std::vector<Rotated>> coarse;  // [template][angle]
  std::vector<RefineStep> refine_steps;      // of config.refine_angle_steps

  [[nodiscard]] float theta(int a) const { return 2.0f * kPi * static_cast<float>(a) / angles; }
  [[nodiscard]] int wrap(int a) const { return ((a % angles) + angles) % angles; }
  /// Off-grid cells around the fine level that the placements around a seed can reach: the
  /// farthest search offset (seeds() and coarseSearch()), a template's reach and its ring.
  [[nodiscard]] int margin(float cell) const {
    return static_cast<int>(std::ceil(max_template_reach + (kRingWidth + kMaxSearchReach) / cell)) + 8;
  }
  /// The same around one seed, whose positions lie within hypot(along, across) of its centre
  /// (coarseSearch(); the refinement's steps and the coarse cells' rounding are within the 8):
  /// the cells its search reads (its count of occupied cells reads max(along, across) + 3 +
  /// max_template_reach). kMaxSearchReach is the farthest along of any seed: the windows of
  /// seeds that search less far were up to 12 cells wider each way than they read.
  [[nodiscard]] int margin(float cell, const Seed& seed) const {
    return static_cast<int>(std::ceil(max_template_reach + kRingWidth / cell + std::hypot(seed.along, seed.across))) + 8;
  }

  std::vector<Seed> seeds(const GridMap& g) const;
  float scoreAt(const GridMap& grid, int t, float rotation, float col, float row, bool half, bool reference) const;
  /// The best few templates' coarse placements around a seed (the fine level's states and
  /// heights only are read: see fineStates()), best first.
  std::vector<Hypothesis> coarseSearch(const LevelMap& fine_map, const LevelMap& coarse_map, const Seed& seed) const;
  /// The cells that refine() reads for these hypotheses (an empty window for none).
  Window refineReads(const std::vector<Hypothesis>& best) const;
  /// The seed's detection, if any: its best hypotheses refined on the fine level.
  std::vector<BodyMatch> refine(const LevelMap& fine_map, const GridMap& g, const std::vector<Hypothesis>& best) const;
};

BodyMatcher::BodyMatcher(TemplateBank bank, const MatchConfig& config, const ComputeConfig& compute)
    : impl_(std::make_unique<Impl>()) {
  impl_->avx2 = compute.avx2 && detail::avx2Available();
  if (bank.templates.empty()) throw InvalidArgument("the template bank is empty");
  if (!(config.angle_step_deg > 0.0f) || config.angle_step_deg > 90.0f)
    throw InvalidArgument(
        fmt::format("match.angle_step_deg must be in (0, 90], got {}", config.angle_step_deg));
  impl_->bank = std::move(bank);
  impl_->config = config;
  if (config.refine_angle_steps < 0 || config.refine_angle_steps > 8)
    throw InvalidArgument(fmt::format("match.refine_angle_steps must be in [0, 8], got {}", config.refine_angle_steps));
  if (!(config.coarse_turn_deg >= 0.0f && config.coarse_turn_deg <= 90.0f))
    throw InvalidArgument(fmt::format("match.coarse_turn_deg must be in [0, 90], got {}", config.coarse_turn_deg));
  if (!(config.coarse_turn_first_deg >= 0.0f && config.coarse_turn_first_deg <= config.coarse_turn_deg))
    throw InvalidArgument(fmt::format("match.coarse_turn_first_deg must be in [0, match.coarse_turn_deg], got {}",
                                      config.coarse_turn_first_deg));
  impl_->angles = std::max(4, static_cast<int>(std::lround(360.0f / config.angle_step_deg)));
  impl_->refine_steps = refineSteps(config.refine_angle_steps);
  const float cell = impl_->bank.cell_size;
  for (const BodyTemplate& t : impl_->bank.templates) {
    std::vector<Eigen::Vector2f> cells;
    for (int r = 0; r < t.rows; ++r)
      for (int c = 0; c < t.cols; ++c)
        if (t.height[static_cast<std::size_t>(r) * t.cols + c] > 0.0f)
          cells.emplace_back(static_cast<float>(c), static_cast<float>(r));
    impl_->template_axis.push_back(shapeOf(cells).axis);
    float reach = 0.0f;
    for (const auto& c : cells)
      reach = std::max(reach, (c - Eigen::Vector2f(t.cols / 2, t.rows / 2)).norm());
    impl_->template_reach.push_back(reach + 1.0f);
    impl_->max_template_reach = std::max(impl_->max_template_reach, reach + 1.0f);
    std::vector<Rotated> f, c;
    for (int a = 0; a < impl_->angles; ++a) {
      f.push_back(rotateTemplate(t, cell, impl_->theta(a), cell, impl_->avx2));
      c.push_back(rotateTemplate(t, cell, impl_->theta(a), 2.0f * cell, impl_->avx2));
      // The half-resolution prefix sums count a run's cells in 16 bits (knownOf()).
      std::size_t hull_cells = 0;  // of the body and its ring
      for (const Run& r : c.back().hull_runs) hull_cells += static_cast<std::size_t>(r.length);
      if (hull_cells >= (std::size_t{1} << 16))
        throw InvalidArgument(fmt::format("template {} is too large: {} cells with its ring at half resolution, "
                                          "at most 65535", t.name, hull_cells));
    }
    // The highest height any rotation expects of a body cell (see the credit bound in
    // coarseSearch()).
    int top = 0;
    std::size_t least_cells = f.front().cells;  // ... and the fewest cells a rotation has
    for (const Rotated& r : f) {
      for (const std::int16_t h : r.wide_h) top = std::max(top, static_cast<int>(h));
      least_cells = std::min(least_cells, r.cells);
    }
    impl_->template_top.push_back(top);
    impl_->template_least_cells.push_back(least_cells);
    impl_->fine.push_back(std::move(f));
    impl_->coarse.push_back(std::move(c));
  }
}

BodyMatcher::~BodyMatcher() = default;
BodyMatcher::BodyMatcher(BodyMatcher&&) noexcept = default;
BodyMatcher& BodyMatcher::operator=(BodyMatcher&&) noexcept = default;

const TemplateBank& BodyMatcher::bank() const { return impl_->bank; }

/// The bounding box of the grid's occupied cells (empty for none).
Window occupiedBox(const GridMap& g) {
  Window box{g.cols, g.rows, 0, 0};
  for (int y = 0; y < g.rows; ++y) {
    const std::uint8_t* row = g.occupied.data() + g.index(0, y);
    int x = 0;
    // 32 cells a step over the empty rows (a LiDAR's grid: 1.27 million cells, most empty).
    while (x + 32 <= g.cols && (load8(row + x) | load8(row + x + 8) | load8(row + x + 16) | load8(row + x + 24)) == 0)
      x += 32;
    while (x + 8 <= g.cols && load8(row + x) == 0) x += 8;
    while (x < g.cols && !row[x]) ++x;
    if (x == g.cols) continue;
    int last = g.cols - 1;
    while (last >= x + 8 && load8(row + last - 7) == 0) last -= 8;
    while (!row[last]) --last;
    box.x0 = std::min(box.x0, x), box.x1 = std::max(box.x1, last + 1);
    box.y0 = std::min(box.y0, y), box.y1 = std::max(box.y1, y + 1);
  }
  return box;
}

/// The occupied cells of each group of occupied cells connected across gaps of up to `join`
/// cells (8-connected after dilation by `join`), in the raster order of each group's first
/// cell; `occupied_box` is occupiedBox(g). Connected by runs: the dilated cells of each row as
/// runs, runs of neighbouring rows that touch (8-connected) joined by union-find, so that the
/// cost follows the runs and not the cells (the group dilation of a LiDAR's grid covers
/// hundreds of thousands of cells).
std::vector<std::vector<Eigen::Vector2f>> regionsOf(const GridMap& g, const Window& occupied_box, int join) {
  // Over the occupied cells' bounding box grown by `join` only: nothing joins beyond it.
  if (occupied_box.empty()) return {};
  const Window box = occupied_box.grown(join, g);
  Scratch& scr = scratch();
  cropInto(g.occupied, g, box, scr.region_crop);
  std::vector<std::uint8_t>& joined = scr.joined;
  dilateBox(scr.region_crop, box.cols(), box.rows(), join, joined);
  struct Span {
    int y, x0, x1;  // cells [x0, x1) of row y of the box
  };
  std::vector<Span> spans;
  std::vector<std::size_t> row_start(static_cast<std::size_t>(box.rows()) + 1, 0);
  constexpr std::uint64_t kZeros = 0, kOnes = 0x0101010101010101ull;
  for (int y = 0; y < box.rows(); ++y) {
    row_start[static_cast<std::size_t>(y)] = spans.size();
    const std::uint8_t* row = joined.data() + static_cast<std::size_t>(y) * box.cols();
    const int cols = box.cols();
    for (int x = 0; x < cols;) {
      while (x + 8 <= cols && load8(row + x) == kZeros) x += 8;
      if (x < cols && !row[x]) {
        ++x;
        continue;
      }
      if (x == cols) break;
      const int from = x;
      while (x + 8 <= cols && load8(row + x) == kOnes) x += 8;
      while (x < cols && row[x]) ++x;
      spans.push_back({y, from, x});
    }
  }
  row_start[static_cast<std::size_t>(box.rows())] = spans.size();
  std::vector<std::size_t> parent(spans.size());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = i;
  const auto find = [&parent](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (int y = 1; y < box.rows(); ++y) {
    // Spans of row y - 1 and row y touch when [x0 - 1, x1] of one meets the other.
    std::size_t a = row_start[static_cast<std::size_t>(y - 1)];
    const std::size_t a_end = row_start[static_cast<std::size_t>(y)];
    for (std::size_t b = a_end; b < row_start[static_cast<std::size_t>(y) + 1]; ++b) {
      while (a < a_end && spans[a].x1 < spans[b].x0) ++a;
      for (std::size_t k = a; k < a_end && spans[k].x0 <= spans[b].x1; ++k) {
        const std::size_t ra = find(k), rb = find(b);
        // The root is the group's first span in raster order.
        if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
      }
    }
  }
  std::vector<std::vector<Eigen::Vector2f>> regions;
  std::vector<std::size_t> region_of(spans.size());
  for (std::size_t i = 0; i < spans.size(); ++i) {
    const std::size_t root = find(i);
    if (root == i) region_of[i] = regions.size(), regions.emplace_back();
    auto& cells = regions[region_of[i] = region_of[root]];
    const Span& sp = spans[i];
    const std::uint8_t* occupied = scr.region_crop.data() + static_cast<std::size_t>(sp.y) * box.cols();
    for (int x = sp.x0; x < sp.x1; ++x)
      if (occupied[x]) cells.emplace_back(static_cast<float>(box.x0 + x), static_cast<float>(box.y0 + sp.y));
  }
  // Dilated cells hold an occupied cell within `join`; a group without one cannot arise.
  return regions;
}

/// Lower and upper corners of the cells' bounding box.
std::pair<Eigen::Vector2f, Eigen::Vector2f> boundsOf(const std::vector<Eigen::Vector2f>& cells) {
  Eigen::Vector2f lo(1e9f, 1e9f), hi(-1e9f, -1e9f);
  for (const auto& c : cells) lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
  return {lo, hi};
}

/// Diagonal of the cells' bounding box [cells].
float extentOf(const std::vector<Eigen::Vector2f>& cells) {
  const auto [lo, hi] = boundsOf(cells);
  return (hi - lo).norm();
}

std::vector<Seed> BodyMatcher::Impl::seeds(const GridMap& g) const {
  const float cell = g.cell_size;
  const float min_cells = config.min_blob_area / (cell * cell);
  std::vector<Seed> out;
  const auto addSeed = [&](const std::vector<Eigen::Vector2f>& part, float reach = 0.24f) {
    const Shape s = shapeOf(part);
    const bool elongated = s.elongation > 1.8f;
    // Search window around the region's centre: long along an elongated region (a body
    // partly out of view or hidden is shorter than its template), small otherwise.
    out.push_back({s.mean, s.axis, elongated, (elongated ? reach : 0.14f) / cell,
                   (elongated ? 0.08f : 0.14f) / cell});
  };
  const int join = std::max(1, static_cast<int>(std::lround(config.join_radius / cell)));
  const Window occupied_box = occupiedBox(g);  // once for both groupings (a LiDAR's grid has a million cells)
  // A region's key: its first cell in raster order. A group of regions (below) is one region
  // alone exactly when the region holding the group's first cell has the group's size.
  const auto keyOf = [&](const std::vector<Eigen::Vector2f>& cells) {
    std::size_t key = std::numeric_limits<std::size_t>::max();
    for (const auto& c : cells) key = std::min(key, g.index(static_cast<int>(c.x()), static_cast<int>(c.y())));
    return key;
  };
  std::unordered_map<std::size_t, std::size_t> size_of_region;  // by key
  for (const auto& cells : regionsOf(g, occupied_box, join)) {
    size_of_region[keyOf(cells)] = cells.size();
    if (static_cast<float>(cells.size()) < min_cells) continue;
    const float extent = extentOf(cells) * cell;
    if (extent <= config.max_blob_extent) {
      addSeed(cells);
      // Two people lying close together make one region: seed its two halves as well (the
      // suppression drops what the halves find twice).
      if (static_cast<float>(cells.size()) * cell * cell > kSplitArea)
        for (const auto& half : splitInTwo(cells))
          if (static_cast<float>(half.size()) >= min_cells) addSeed(half);
      continue;
    }
    // A large region (a body against furniture, or furniture alone): seed every 0.5 m tile
    // that holds enough of it, shaped by its cells within 0.9 m.
    const auto [lo, hi] = boundsOf(cells);
    const float tile = 0.5f / cell, radius = 0.9f / cell;
    for (float ty = lo.y(); ty <= hi.y(); ty += tile)
      for (float tx = lo.x(); tx <= hi.x(); tx += tile) {
        const Eigen::Vector2f centre(tx + tile / 2, ty + tile / 2);
        std::vector<Eigen::Vector2f> near;
        int inside = 0;
        for (const auto& c : cells) {
          const Eigen::Vector2f d = c - centre;
          if (d.squaredNorm() <= radius * radius) near.push_back(c);
          inside += std::abs(d.x()) <= tile / 2 && std::abs(d.y()) <= tile / 2;
        }
        if (static_cast<float>(inside) >= 0.25f * min_cells) addSeed(near);
      }
  }
  // A body whose clothing returns no depth falls apart into pieces (a torso, two shoes):
  // regions within kGroupGap of each other are searched together too.
  const int group = std::max(join + 1, static_cast<int>(std::lround(kGroupGap / cell)));
  for (const auto& cells : regionsOf(g, occupied_box, group)) {
    if (static_cast<float>(cells.size()) < min_cells) continue;
    if (size_of_region[keyOf(cells)] == cells.size()) continue;  // one piece, searched above
    // The pieces' centroid is pulled toward the densest piece: search farther along.
    if (extentOf(cells) * cell <= kGroupExtent) addSeed(cells, kMaxSearchReach);
  }
  return out;
}

std::vector<Hypothesis> BodyMatcher::Impl::coarseSearch(const LevelMap& fine_map, const LevelMap& coarse_map,
                                                        const Seed& seed) const {
  // 1. Coarse search: every template, the rotations that align its principal axis with the
  //    region's (all rotations for a round region), positions around the region's centre; along
  //    an elongated region in two rounds, every template turned a little from the axis, then
  //    the best few further (MatchConfig::coarse_turn_first_deg).
  constexpr std::size_t kKeep = 4;
  const float ca = std::cos(seed.axis), sa = std::sin(seed.axis);
  const float step_deg = 360.0f / static_cast<float>(angles);
  const int half_span = static_cast<int>(std::lround(config.coarse_turn_deg / step_deg));
  const int first_span = static_cast<int>(std::lround(config.coarse_turn_first_deg / step_deg));

  // A template whose reach around the searched positions holds too few occupied cells to
  // score the threshold wherever it is placed is skipped. With x occupied cells among its n
  // body cells, each earning at most 1, and no other known cell (they could only cost), its
  // score is at most x / sqrt(n * max(x, kMinKnown n)) (the normaliser of placementScoreAt),
  // times a shape factor of at most 1. Exact without occluded_credit (with it, shadowed cells
  // earn too). The bound once was x / n, right for a body seen in full only: it skipped
  // templates over half-seen bodies that would have scored above the bar, which on LiDAR scans
  // (the near half of a body seen) cost recall, 0.904 against 0.933 at the same threshold on
  // the seed 5000 lidar scans. Distances of the occupied cells from the seed, sorted, give x.
  // n is the fewest body cells of any rotation (rotations resample the template, a few percent
  // either way): it was the first rotation's, which is no bound for a rotation with fewer cells
  // (the seed 9100 makehuman_lidar axis error, 10.0 -> 9.9 deg, when it was made the fewest).
  const float search_reach = std::max(seed.along, seed.across) + 3.0f;
  const float max_reach = search_reach + max_template_reach;
  //
  // A cell higher than every height the template expects earns less than 1: one h units (mm)
  // above the template's highest, e units, earns at most 0.5 + 0.5 max(0, 1 - (h - e) / 120)
  // (its first-pass credit, kOccupiedBase and kHeightWeight). A template passing the count is
  // skipped too when the best of these credits cannot score the threshold: with x cells, the
  // x best credits' sum over sqrt(n max(x, kMinKnown n)), at most, over every x, with n the
  // fewest body cells of any rotation (detail::creditBound(); exact in the same sense). A box, a
  // chair's seat or a standing person within reach earns half a cell's credit a cell: the
  // 128-beam scan's box took two thirds of its coarse placements, every template of it pruned
  // placement by placement (3 frames: 220.7 -> 192.3 M instructions; five_people 188.2 ->
  // 151.9 M, paper16 81.9 -> 82.1 M; the comparison set, the seed 9100 and the seed 5000
  // reports unchanged). The heights are counted over the whole search's reach, for every
  // template (more cells than a template's own reach holds: a looser bound, still a bound), from
  // 0 to every template's top and kCreditUnits more, the last bin holding every height above
  // (they all earn kOccupiedBase only).
  const int height_bins = *std::max_element(template_top.begin(), template_top.end()) + kCreditUnits + 2;
  std::vector<float> distances;
  std::vector<int> at_or_below(static_cast<std::size_t>(height_bins) + 1, 0);  // [h + 1]: cells no higher than h
  const int x0 = std::max(fine_map.x0, static_cast<int>(seed.center.x() - max_reach));
  const int x1 = std::min(fine_map.x0 + fine_map.cols - 1, static_cast<int>(seed.center.x() + max_reach) + 1);
  const int y0 = std::max(fine_map.y0, static_cast<int>(seed.center.y() - max_reach));
  const int y1 = std::min(fine_map.y0 + fine_map.rows - 1, static_cast<int>(seed.center.y() + max_reach) + 1);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const std::size_t i = static_cast<std::size_t>(y - fine_map.y0) * fine_map.cols + (x - fine_map.x0);
      if (fine_map.state[i] != kOccupied) continue;
      distances.push_back((Eigen::Vector2f(x, y) - seed.center).norm());
      const int h = heightUnits(fine_map.height[i]);  // what LevelMap::pack() gives it in top_units
      ++at_or_below[static_cast<std::size_t>(std::min(h, height_bins - 1)) + 1];
    }
  std::sort(distances.begin(), distances.end());
  for (int h = 0; h < height_bins; ++h) at_or_below[static_cast<std::size_t>(h) + 1] += at_or_below[static_cast<std::size_t>(h)];
  // Whether template t's best credits could score the threshold (see above).
  const auto creditsCanScore = [&](int t) {
    return detail::creditBound(at_or_below.data(), height_bins, static_cast<int>(distances.size()),
                               template_top[static_cast<std::size_t>(t)],
                               static_cast<float>(template_least_cells[static_cast<std::size_t>(t)]), kMinKnown,
                               kScoreUnits, kCreditUnits, config.score_threshold) >= config.score_threshold;
  };

  // The rotation that lays template t's principal axis along the region's (one of two).
  const auto alongAxis = [&](int t) {
    return static_cast<int>(std::lround((seed.axis - template_axis[t]) / (2.0f * kPi) * angles));
  };
  // The order the templates are searched in. Each template's search is pruned against the best
  // it has found and, once kKeep templates are kept, against the kKeep-th best of them, so the
  // sooner the good ones are searched the less the others cost. Along an elongated region the
  // templates go by a probe: the coarse score at the region's centre with the template along the
  // region's axis, either way (pruned against the kKeep-th best probe: a pruned probe orders its
  // template last, in the bank's order). The order changes what is pruned, not what is kept
  // (pruning is exact; the screen and ties are not quite, and on the comparison set of the
  // README's Speed section every detection stayed the same), and the probes cost about 1 % of
  // the coarse search's placements. Callgrind, 3 frames: paper16 151.4 -> 138.5 M instructions,
  // the 128-beam scan 315.0 -> 304.4 M (its box is a round region, searched as before).
  std::vector<std::pair<float, int>> by_probe;  // (probe, template), best first
  std::vector<float> probes;                 // best first
  const int centre_col = halfCellOf(seed.center.x()), centre_row = halfCellOf(seed.center.y());
  const float least_coarse = kCoarseFloor * config.score_threshold;  // the coarse floor's least
  for (int t = 0; t < static_cast<int>(bank.templates.size()); ++t) {
    const auto within = std::upper_bound(distances.begin(), distances.end(),
                                         search_reach + template_reach[t]) - distances.begin();
    const float occupied = static_cast<float>(within), n = static_cast<float>(template_least_cells[t]);
    if (occupied / std::sqrt(n * std::max(occupied, kMinKnown * n)) < config.score_threshold) continue;
    if (!creditsCanScore(t)) continue;
    float probe = 0.0f;
    if (seed.elongated) {
      const float bar = probes.size() >= kKeep ? probes[kKeep - 1] : 0.0f;
      for (const int flip : {0, angles / 2})
        probe = std::max(probe, placementScore(coarse_map, coarse[t][wrap(alongAxis(t) + flip)], centre_col,
                                               centre_row, std::max(bar, probe)));
      probes.insert(std::upper_bound(probes.begin(), probes.end(), probe, std::greater<>()), probe);
    }
    by_probe.push_back({probe, t});
  }
  std::stable_sort(by_probe.begin(), by_probe.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  // Positions around the centre, nearest first (for the same reason: a template's own best found
  // early prunes the rest of its placements), and rotations nearest the region's axis first.
  std::vector<Eigen::Vector2f> offsets;  // (along, across) [fine cells]
  for (float s = -seed.along; s <= seed.along; s += 2.0f * kCoarsePositionStride)
    for (float q = -seed.across; q <= seed.across; q += 2.0f * kCoarsePositionStride) offsets.emplace_back(s, q);
  std::stable_sort(offsets.begin(), offsets.end(), [](const Eigen::Vector2f& x, const Eigen::Vector2f& y) {
    return x.squaredNorm() < y.squaredNorm();
  });
  // Their half-resolution cells, the same for every template and rotation.
  std::vector<std::pair<int, int>> positions;
  for (const Eigen::Vector2f& o : offsets) {
    const Eigen::Vector2f p = seed.center + o.x() * Eigen::Vector2f(ca, sa) + o.y() * Eigen::Vector2f(-sa, ca);
    positions.emplace_back(halfCellOf(p.x()), halfCellOf(p.y()));
  }
  // From the axis [rotation steps], nearest first: -1, 1, -3, 3, ... out to the half span (one
  // step either way at least), the coarse angle stride apart and none on the axis itself (the
  // refinement turns a step either way: the axis lies between two coarse rotations).
  static_assert(kCoarseAngleStride == 2, "the turns are the odd rotation steps");
  std::vector<int> turns;
  for (int d = 1; d <= std::max(1, half_span); d += kCoarseAngleStride) turns.push_back(-d), turns.push_back(d);
  // The turns of the first round, every template's (see MatchConfig::coarse_turn_first_deg).
  const std::size_t first_turns = static_cast<std::size_t>(std::count_if(
      turns.begin(), turns.end(), [first_span](int d) { return std::abs(d) <= std::max(1, first_span); }));
  // The rotations of template t at turns [from, to), both ways along the axis.
  const auto turnedAngles = [&](int t, std::size_t from, std::size_t to) {
    std::vector<int> angle_set;
    for (std::size_t i = from; i < to; ++i)
      for (const int flip : {0, angles / 2}) angle_set.push_back(wrap(alongAxis(t) + flip + turns[i]));
    return angle_set;
  };
  // The least coarse score worth keeping beside the best of the templates in `tops` but
  // template `except`: the kKeep-th best of them (those under least_coarse are not kept, and
  // cannot raise it), and the least worth refining at all.
  const auto floorBeside = [&](const std::vector<Hypothesis>& tops, int except) {
    std::array<float, kKeep> highest;  // best first
    highest.fill(-std::numeric_limits<float>::infinity());
    for (const Hypothesis& h : tops)
      if (h.t != except && h.score > highest.back()) {
        highest.back() = h.score;
        std::sort(highest.begin(), highest.end(), std::greater<>());
      }
    return std::max(least_coarse, highest.back());
  };
  // Template top.t at the rotations angle_set and every position, from its best so far `top`,
  // pruned below that and the floor.
  RunEntries run_entries;
  const auto searchRotations = [&](const std::vector<int>& angle_set, float coarse_floor, Hypothesis& top) {
    for (const int a : angle_set) {
      const Rotated& rt = coarse[top.t][a];
      for (const auto& [col, row] : positions) {
        const float score =
            placementScore(coarse_map, rt, col, row, std::max(top.score, coarse_floor),
                           kCoarseScreen * std::max(top.score, coarse_floor), run_entries);
        if (score > top.score) top = {score, top.t, a, col, row};
      }
    }
  };

  std::vector<Hypothesis> tops;  // every template's best, in the probe's order
  for (const auto& [probe, t] : by_probe) {
    std::vector<int> angle_set;
    if (seed.elongated) {
      angle_set = turnedAngles(t, 0, first_turns);
    } else {
      for (int a = 0; a < angles; a += kCoarseAngleStride) angle_set.push_back(a);
    }
    Hypothesis top{-1.0f, t, 0, 0, 0};
    // Coarse placements far below the threshold are not refined. This is an approximation: the
    // half-resolution score is close to the full one, not equal to it (seed 5000 sweeps). Nor
    // are those below the kKeep-th best template so far, which could not be kept (exact).
    searchRotations(angle_set, floorBeside(tops, -1), top);
    tops.push_back(top);
  }
  // The second round: the kKeep best templates of the first at the farther turns (in the
  // probe's order after those kept, when fewer were: a person whose best pose lies past the
  // first round's turns may leave every template under the floor there). Each is pruned below
  // its own best and the kKeep-th best of the others, as in the first round.
  if (seed.elongated && first_turns < turns.size()) {
    std::vector<std::size_t> order(tops.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return tops[x].score > tops[y].score; });
    for (std::size_t k = 0; k < std::min(order.size(), kKeep); ++k) {
      Hypothesis& top = tops[order[k]];
      searchRotations(turnedAngles(top.t, first_turns, turns.size()), floorBeside(tops, top.t), top);
    }
  }
  // The pruning above compares the evidence before the shape factor with the floor; a template
  // whose best placement, factor and all, scores under it is not refined either (the box beside
  // a LiDAR scan's person was, every template of it: 128 beams 289.3 -> 283.5 M instructions;
  // the comparison set and the seed 9100 reports unchanged).
  std::vector<Hypothesis> best;  // the best few, distinct templates
  for (const Hypothesis& h : tops)
    if (h.score >= least_coarse) best.push_back(h);
  std::sort(best.begin(), best.end(),
            [](const Hypothesis& x, const Hypothesis& y) { return x.score > y.score; });
  if (best.size() > kKeep) best.resize(kKeep);
  return best;
}

Window BodyMatcher::Impl::refineReads(const std::vector<Hypothesis>& best) const {
  Window r = Window::none();
  for (const Hypothesis& h : best) {
    if (h.score <= 0.0f) continue;  // not refined (see refine())
    for (const RefineStep& st : refine_steps) {
      const Rotated& t = fine[h.t][wrap(h.a + st.da)];
      const int col = 2 * h.col + st.dc, row = 2 * h.row + st.dr;
      r.include({col + t.lo_dc, row + t.lo_dr, col + t.hi_dc + 1, row + t.hi_dr + 1});
    }
  }
  return r;
}

std::vector<BodyMatch> BodyMatcher::Impl::refine(const LevelMap& fine_map, const GridMap& g,
                                                 const std::vector<Hypothesis>& best) const {
  // 2. Refine the best few at full resolution, over the coarse search's steps: rotations
  //    within one coarse angle stride, positions within one coarse position stride. A
  //    placement is pruned below the winner so far and below the threshold: a winner under the
  //    threshold is no detection, so which one it would be does not matter (exact). The screen
  //    (approximate, see kRefineScreen) takes the same bar; with no winner yet it did not
  //    screen at all. A hypothesis under the threshold was refined in full against its own low
  //    winner: the box beside the 128-beam scan's person (before the coarse floor applied to the
  //    factor's scores too; callgrind 3 frames 304.4 -> 289.3 M instructions), the 16-beam
  //    scan's box, whose coarse templates score 0.35 (the screen's bar: 306.8 -> 276.9 M), and
  //    furniture whose coarse scores lie between the floor and the threshold (office1's seeds,
  //    0.29-0.30). The comparison set and the seed 9100 reports came out the same.
  Hypothesis winner{-1.0f, 0, 0, 0, 0};
  const std::vector<RefineStep>& steps = refine_steps;
  int winner_order = 0;
  for (std::size_t hi = 0; hi < best.size(); ++hi) {
    const Hypothesis& h = best[hi];
    if (h.score <= 0.0f) continue;
    for (const RefineStep& st : steps) {
      const int a = wrap(h.a + st.da);
      const int col = 2 * h.col + st.dc, row = 2 * h.row + st.dr;
      const float bar = std::max(winner.score, config.score_threshold);
      const float score = placementScore(fine_map, fine[h.t][a], col, row, bar, kRefineScreen * bar);
      const int order = static_cast<int>(hi) * static_cast<int>(steps.size()) + st.order;
      if (score > winner.score || (score == winner.score && order < winner_order))
        winner = {score, h.t, a, col, row}, winner_order = order;
    }
  }
  if (winner.score < config.score_threshold) return {};
  const BodyTemplate& t = bank.templates[winner.t];
  const float th = theta(winner.a);
  const Eigen::Matrix2f R = Eigen::Rotation2Df(th).toRotationMatrix();
  BodyMatch m;
  m.score = winner.score;
  m.template_index = winner.t;
  m.center = g.cellCenter(static_cast<float>(winner.col), static_cast<float>(winner.row));
  m.head = m.center + R * t.head;
  m.feet = m.center + R * t.feet;
  const Eigen::Vector2f axis = m.head - m.feet;
  m.heading = std::atan2(axis.y(), axis.x());
  m.length = t.length;
  m.width = t.width;
  return {m};
}

namespace {

/// Where the search around the seeds reads, and the window the levels are built over.
struct MatchArea {
  Window read;    // each seed's centre grown by its margin (its farthest search offset, a
                  // template's reach and its ring: Impl::margin()), on the grid or not
  Window window;  // read grown by 16 cells (the band along the window's edges where states may
                  // differ from the whole grid's, fineLevel()) within the grid, starting on even
                  // cells for the half-resolution level
};

/// The levels are built over the seeds' window only: a LiDAR's grid has a million cells, most
/// of them far from anything.
template <class MarginOf>
MatchArea matchArea(const GridMap& g, const std::vector<Seed>& seeds, const MarginOf& marginOf) {
  MatchArea area;
  Window& r = area.read;
  r = Window::none();
  for (const Seed& s : seeds) {
    const int margin = marginOf(s);
    const int x = static_cast<int>(std::floor(s.center.x())), y = static_cast<int>(std::floor(s.center.y()));
    r.include({x - margin, y - margin, x + margin + 1, y + margin + 1});
  }
  Window& w = area.window;
  w = r.grown(16, g);
  w.x0 -= w.x0 % 2, w.y0 -= w.y0 % 2;
  return area;
}

}  // namespace

std::vector<BodyMatch> BodyMatcher::match(const GridMap& grid) const {
  if (grid.cols < 0 || grid.rows < 0)
    throw InvalidArgument(fmt::format("grid of {} x {} cells: negative size", grid.cols, grid.rows));
  if (grid.cols == 0 || grid.rows == 0) return {};
  // A grid built by hand must hold cols x rows cells in each layer: the levels read them all.
  const std::size_t cells = static_cast<std::size_t>(grid.cols) * static_cast<std::size_t>(grid.rows);
  if (grid.occupied.size() != cells || grid.free.size() != cells || grid.max_height.size() != cells)
    throw InvalidArgument(fmt::format("grid of {} x {} cells has layers of {}, {} and {} cells", grid.cols,
                                      grid.rows, grid.occupied.size(), grid.free.size(), grid.max_height.size()));
  if (std::abs(grid.cell_size - impl_->bank.cell_size) > 1e-6f)
    throw InvalidArgument(fmt::format("grid cell size {} m differs from the template bank's {} m",
                                      grid.cell_size, impl_->bank.cell_size));
  // The levels live in this thread's buffers, reused from frame to frame. Named through
  // references: a worker thread naming the thread_local itself would get its own, empty one.
  thread_local LevelMap fine_buffer, coarse_buffer;
  LevelMap& fine_map = fine_buffer;
  LevelMap& coarse_map = coarse_buffer;
  const std::vector<Seed> seeds = impl_->seeds(grid);
  if (seeds.empty()) return {};
  const MatchArea area = matchArea(grid, seeds, [&](const Seed& s) { return impl_->margin(grid.cell_size, s); });
  // The coarse search reads the half-resolution level and, of the fine one, only its states and
  // heights (each seed's occupied cells); the refinement reads the fine level around the best
  // few hypotheses. So the fine level's free cells are marked near occupied ones, and its
  // placement arrays laid out, after the coarse search and only over the cells the refinement
  // reads (within the window) and the near-free marking's reach more: the same states and
  // arrays there as over the whole window (the ScoresAreTheWholeGrids test), and none where
  // nothing is refined (callgrind, 3 frames: 128 beams 182.5 -> 176.9 M instructions, paper16
  // 79.4 -> 78.0 M, five_people 150.2 -> 145.5 M).
  fineStates(grid, impl_->config.occluded_credit, area.window, fine_map);
  coarseLevel(fine_map, padsFor(area.window, area.read), coarse_map);
  coarse_map.avx2 = impl_->avx2;
  // Seeds are independent; results are kept in seed order, so they do not depend on the
  // number of threads.
  const int threads = std::clamp(impl_->config.threads, 1, 64);
  const auto forEachSeed = [&](const auto& work) {
    if (threads == 1 || seeds.size() < 2) {
      for (std::size_t i = 0; i < seeds.size(); ++i) work(i);
      return;
    }
    std::atomic<std::size_t> next{0};
    std::vector<std::thread> pool;
    for (int k = 0; k < threads; ++k)
      pool.emplace_back([&] {
        for (std::size_t i; (i = next++) < seeds.size();) work(i);
      });
    for (auto& th : pool) th.join();
  };
  std::vector<std::vector<Hypothesis>> hypotheses(seeds.size());
  forEachSeed([&](std::size_t i) { hypotheses[i] = impl_->coarseSearch(fine_map, coarse_map, seeds[i]); });
  Window reads = Window::none();
  for (const std::vector<Hypothesis>& best : hypotheses) reads.include(impl_->refineReads(best));
  if (reads.empty()) return {};  // nothing to refine
  const Window refined = reads.grownWithin(nearCells(grid.cell_size), area.window);
  cropLevel(fine_map, refined);
  finishFineLevel(fine_map, grid, padsFor(refined, reads));
  fine_map.avx2 = impl_->avx2;
  std::vector<std::vector<BodyMatch>> per_seed(seeds.size());
  forEachSeed([&](std::size_t i) { per_seed[i] = impl_->refine(fine_map, grid, hypotheses[i]); });
  std::vector<BodyMatch> all;
  for (auto& v : per_seed) all.insert(all.end(), v.begin(), v.end());
  std::stable_sort(all.begin(), all.end(),
                   [](const BodyMatch& a, const BodyMatch& b) { return a.score > b.score; });
  std::vector<BodyMatch> kept;
  const float nms2 = impl_->config.nms_distance * impl_->config.nms_distance;
  for (const BodyMatch& m : all) {
    const bool suppressed = std::any_of(kept.begin(), kept.end(), [&](const BodyMatch& k) {
      return (k.center - m.center).squaredNorm() < nms2;
    });
    if (!suppressed) kept.push_back(m);
  }
  return kept;
}

float BodyMatcher::scoreAt(const GridMap& grid, int t, float rotation, float col, float row, Level level) const {
  return impl_->scoreAt(grid, t, rotation, col, row, level == Level::kHalf, false);
}

float BodyMatcher::referenceScoreAt(const GridMap& grid, int t, float rotation, float col, float row,
                                    Level level) const {
  return impl_->scoreAt(grid, t, rotation, col, row, level == Level::kHalf, true);
}

float BodyMatcher::Impl::scoreAt(const GridMap& grid, int t, float rotation, float col, float row, bool half,
                                 bool reference) const {
  LevelMap fine_map, coarse_map;
  const int reach = margin(grid.cell_size);
  fineLevel(grid, config.occluded_credit, Window{0, 0, grid.cols, grid.rows},
            Window{-reach, -reach, grid.cols + reach, grid.rows + reach}, fine_map);
  if (half) coarseLevel(fine_map, fine_map.pad, coarse_map, /*vectorized=*/!reference);
  fine_map.avx2 = coarse_map.avx2 = avx2;
  const int a = wrap(static_cast<int>(std::lround(rotation / (2.0f * kPi) * angles)));
  const Rotated& rt = (half ? coarse : fine).at(static_cast<std::size_t>(t)).at(static_cast<std::size_t>(a));
  // The search's own rounding to a coarse cell.
  const int c = half ? halfCellOf(col) : static_cast<int>(std::lround(col));
  const int r = half ? halfCellOf(row) : static_cast<int>(std::lround(row));
  const LevelMap& m = half ? coarse_map : fine_map;
  RunEntries run_entries;
  return reference ? placementScoreAt<false, true>(m, rt, c, r, -1e9f, -1.0f, run_entries)
                   : placementScore(m, rt, c, r, -1e9f);
}

}  // namespace gppc
