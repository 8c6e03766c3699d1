// The per-point pass of rasterizeAboveGround(), written once for any SIMD width and compiled
// once per instruction set: rasterize_above_ground.cpp includes it for SSE2 (four lanes, every
// x86-64 CPU; NEON on ARM), rasterize_avx2.cpp for AVX2 (eight lanes, taken where the CPU has
// it). Both give the same grid bit for bit: each lane does the same IEEE operations in the
// same order, and the AVX2 file is compiled without FMA and without contraction.
//
// Each includer defines GPPC_RASTER_KERNEL_NS, the namespace of its copy, and a lane traits
// struct L with
//   L::F, L::I          float and int32 vectors of L::kWidth lanes (GCC vector extensions);
//   L::load(xyz, x, y, z)  L::kWidth packed points (x y z each) as their coordinates' lanes;
//   L::bits(m)          bit j set where lane j of a comparison's result is true.
// Every function here is a template on L in that namespace and calls nothing but L and
// compiler builtins, so no function compiled for AVX2 can stand in, at link time, for one that
// baseline code calls (an inline function of a shared header, compiled in both files, is one
// symbol, and the linker keeps either copy).
//
// Deliberately without include guard: included once per instruction set.

#include <cstddef>
#include <cstdint>

#include "raster_pass.hpp"

namespace gppc::detail::GPPC_RASTER_KERNEL_NS {

/// The constants of projectAboveGround's per-point arithmetic, one per lane.
template <class L>
struct Coefficients {
  using F = typename L::F;
  F nx, ny, nz, d;      // the plane
  F ox, oy, oz;         // the frame's origin
  F ux, uy, uz;         // its u axis
  F vx, vy, vz;         // its v axis
  F threshold, growth;  // the ground band t + g r^2
  F min_h, max_h, max_range2, inv_cell;

  explicit Coefficients(const RasterScalars& s)
      : nx(F{} + s.nx), ny(F{} + s.ny), nz(F{} + s.nz), d(F{} + s.d), ox(F{} + s.ox),
        oy(F{} + s.oy), oz(F{} + s.oz), ux(F{} + s.ux), uy(F{} + s.uy), uz(F{} + s.uz),
        vx(F{} + s.vx), vy(F{} + s.vy), vz(F{} + s.vz), threshold(F{} + s.threshold),
        growth(F{} + s.growth), min_h(F{} + s.min_h), max_h(F{} + s.max_h),
        max_range2(F{} + s.max_range2), inv_cell(F{} + s.inv_cell) {}
};

/// L::kWidth points as projectAboveGround sees them: height, plane coordinates, and which
/// are floor and which obstacles (the rest are dropped).
template <class L>
struct Classified {
  typename L::F h, u, v;
  typename L::I floor, above;
};

/// projectAboveGround's tests on L::kWidth points. Each quantity is the scalar code's,
/// operation for operation (Eigen 3.4 sums a 3-vector's dot product as a0 b0 + (a1 b1 + a2 b2)),
/// so the lanes agree with it to the bit and the same points land in the same cells; the
/// RasterizeAboveGround tests compare the grids exactly and would catch another order.
template <class L>
[[gnu::always_inline]] inline Classified<L> classify(typename L::F x, typename L::F y, typename L::F z,
                                                     const Coefficients<L>& c) {
  using F = typename L::F;
  Classified<L> r;
  r.h = (c.nx * x + (c.ny * y + c.nz * z)) + c.d;                     // Plane::signedDistance
  const F band = c.threshold + c.growth * (x * x + (y * y + z * z));  // groundBand
  const F qx = x - c.ox, qy = y - c.oy, qz = z - c.oz;                // GroundFrame::toPlane
  r.u = c.ux * qx + (c.uy * qy + c.uz * qz);
  r.v = c.vx * qx + (c.vy * qy + c.vz * qz);
  // Ordered comparisons are false on NaN, so a point with a NaN coordinate fails both (its h is
  // NaN), and one with an infinite coordinate fails the range (its u^2 + v^2 is inf or NaN, and
  // max_range2 is finite): no separate test of finiteness, and a finite point's tests are the
  // complements of the scalar code's.
  const auto kept = (r.h >= -band) & (r.u * r.u + r.v * r.v <= c.max_range2);
  r.floor = kept & (r.h < band);
  r.above = kept & ~(r.h < band) & ~(r.h < c.min_h) & (r.h <= c.max_h);
  return r;
}

/// floor(x) of each lane as an integer, for |x| < 2^31 (std::floor's value: truncated toward
/// zero, less one where that is above x).
template <class L>
[[gnu::always_inline]] inline typename L::I floorOf(typename L::F x) {
  const auto i = __builtin_convertvector(x, typename L::I);
  return i + (__builtin_convertvector(i, typename L::F) > x);  // a true comparison is -1
}

/// One pass over n packed points: the floor and finite points counted, with kBounds the lattice
/// cells of the floor and obstacle points (before the floor), and with kMark their marks in the
/// target: a floor point marks its cell seen, an obstacle its cell occupied and its height. The
/// kept lanes' cells are inside the target (the caller sizes it); the others (NaN, far away)
/// take lattice cell (0, 0), so that no lane converts a value an int cannot hold, and mark
/// nothing. With kMark and kObstacles, the obstacles' bits too (RasterTarget::obstacles). The
/// last block is padded with NaN points, which no ordered comparison keeps.
template <class L, bool kBounds, bool kMark, bool kObstacles>
void pass(const float* xyz, std::size_t n, const RasterScalars& s, const RasterTarget& to,
          RasterPassResult& out) {
  using F = typename L::F;
  using I = typename L::I;
  constexpr int W = L::kWidth;
  const Coefficients<L> c(s);
  const F none_lo = F{} + __FLT_MAX__, none_hi = F{} - __FLT_MAX__;
  F lo_c = none_lo, lo_r = none_lo, hi_c = none_hi, hi_r = none_hi;
  I floor_count{}, finite_count{};
  const I col0 = I{} + to.col0, row0 = I{} + to.row0;
  // The target's arrays in locals: a store through a byte pointer may alias anything, the
  // target itself included, so the compiler would load its pointers again after every mark.
  std::uint8_t* const seen = to.seen;
  std::uint8_t* const occupied = to.occupied;
  float* const max_height = to.max_height;
  std::uint8_t* const obstacles = to.obstacles;
  const int width = to.width;
  const auto visit = [&](F x, F y, F z, std::size_t first) [[gnu::always_inline]] {
    const Classified<L> p = classify<L>(x, y, z, c);
    const I kept = p.floor | p.above;
    floor_count -= p.floor;  // a true lane is -1
    finite_count -= (x * 0.0f + (y * 0.0f + z * 0.0f)) == F{};  // x * 0 is 0 when x is finite
    if constexpr (kMark) {
      if constexpr (kObstacles) {  // W points from `first`, a multiple of W, within one byte
        std::uint8_t& byte = obstacles[first / 8];
        const unsigned shift = static_cast<unsigned>(first % 8);
        byte = static_cast<std::uint8_t>((shift == 0 ? 0u : byte) | static_cast<unsigned>(L::bits(p.above)) << shift);
      }
      if (L::bits(kept) == 0) return;
    }
    const F col = (kept ? p.u : F{}) * c.inv_cell, row = (kept ? p.v : F{}) * c.inv_cell;
    if constexpr (kBounds) {
      // A dropped lane as all ones, a NaN, which the min and max pass over (their comparison is
      // false on it, and they keep the bound).
      const I dropped = ~kept;
      const F kept_col = reinterpret_cast<F>(reinterpret_cast<I>(col) | dropped);
      const F kept_row = reinterpret_cast<F>(reinterpret_cast<I>(row) | dropped);
      lo_c = kept_col < lo_c ? kept_col : lo_c, hi_c = hi_c < kept_col ? kept_col : hi_c;
      lo_r = kept_row < lo_r ? kept_row : lo_r, hi_r = hi_r < kept_row ? kept_row : hi_r;
    }
    if constexpr (kMark) {
      const I cell = (floorOf<L>(row) - row0) * width + (floorOf<L>(col) - col0);  // < 2^26 cells
      const int floor_bits = L::bits(p.floor), above_bits = L::bits(p.above);
      for (int j = 0; j < W; ++j) {
        const auto i = static_cast<std::size_t>(cell[j]);
        if (floor_bits >> j & 1) {
          seen[i] = 1;
        } else if (above_bits >> j & 1) {
          occupied[i] = 1;
          if (max_height[i] < p.h[j]) max_height[i] = p.h[j];  // std::max's choice
        }
      }
    }
  };
  std::size_t k = 0;
  F x, y, z;
  static_assert(8 % W == 0, "a block's obstacle bits lie in one byte");
  for (; k + W <= n; k += W) {
    L::load(xyz + 3 * k, x, y, z);
    visit(x, y, z, k);
  }
  if (k < n) {
    float tail[3 * W];
    for (int i = 0; i < 3 * W; ++i)
      tail[i] = static_cast<std::size_t>(i) < 3 * (n - k) ? xyz[3 * k + static_cast<std::size_t>(i)]
                                                          : __builtin_nanf("");
    L::load(tail, x, y, z);
    visit(x, y, z, k);
  }
  RasterPassResult r{__FLT_MAX__, __FLT_MAX__, -__FLT_MAX__, -__FLT_MAX__, 0, 0};
  for (int j = 0; j < W; ++j) {
    if (lo_c[j] < r.lo_c) r.lo_c = lo_c[j];
    if (r.hi_c < hi_c[j]) r.hi_c = hi_c[j];
    if (lo_r[j] < r.lo_r) r.lo_r = lo_r[j];
    if (r.hi_r < hi_r[j]) r.hi_r = hi_r[j];
    r.ground_inliers += floor_count[j], r.finite += finite_count[j];
  }
  out = r;
}

}  // namespace gppc::detail::GPPC_RASTER_KERNEL_NS
