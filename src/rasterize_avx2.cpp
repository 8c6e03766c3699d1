// rasterizeAboveGround()'s per-point pass eight points at a time, for CPUs with AVX2. Built
// only on x86-64, with -mavx2 -mno-fma -ffp-contract=off (CMakeLists.txt): without FMA every
// product is rounded before its sum, as in the baseline pass, so both give the same grid bit
// for bit. Called only where avx2Available() (cpu_features.hpp).
//
// Nothing in this file may be a function that baseline code could also call: the kernel is a
// template on the lane traits below, in a namespace of its own, and calls only them and
// compiler builtins (see raster_kernel.hpp). Keep standard-library calls out of it.

#include <immintrin.h>

#define GPPC_RASTER_KERNEL_NS avx2
#include "raster_kernel.hpp"

namespace gppc::detail {

namespace avx2 {

struct Lanes8 {
  static constexpr int kWidth = 8;
  using F = float __attribute__((vector_size(32)));
  using I = int __attribute__((vector_size(32)));

  /// Eight packed points: the baseline's seven in-lane shuffles of four points (see
  /// loadPoints() in lanes.hpp), on points 0-3 in the low 128 bits and 4-7 in the high ones.
  [[gnu::always_inline]] static void load(const float* xyz, F& x, F& y, F& z) {
    // a = x0 y0 z0 x1 | x4 y4 z4 x5, b = y1 z1 x2 y2 | y5 z5 x6 y6, c = z2 x3 y3 z3 | z6 x7 y7 z7
    const F a = reinterpret_cast<F>(_mm256_loadu2_m128(xyz + 12, xyz));
    const F b = reinterpret_cast<F>(_mm256_loadu2_m128(xyz + 16, xyz + 4));
    const F c = reinterpret_cast<F>(_mm256_loadu2_m128(xyz + 20, xyz + 8));
    x = __builtin_shuffle(a, __builtin_shuffle(b, c, I{2, 2, 9, 9, 6, 6, 13, 13}), I{0, 3, 8, 10, 4, 7, 12, 14});
    y = __builtin_shuffle(__builtin_shuffle(a, b, I{1, 1, 8, 8, 5, 5, 12, 12}),
                          __builtin_shuffle(b, c, I{3, 3, 10, 10, 7, 7, 14, 14}), I{0, 2, 8, 10, 4, 6, 12, 14});
    z = __builtin_shuffle(__builtin_shuffle(a, b, I{2, 2, 9, 9, 6, 6, 13, 13}), c, I{0, 2, 8, 11, 4, 6, 12, 15});
  }
  [[gnu::always_inline]] static int bits(I m) { return _mm256_movemask_ps(reinterpret_cast<__m256>(m)); }
};

}  // namespace avx2

void rasterPassAvx2(const float* xyz, std::size_t n, const RasterScalars& s, const RasterTarget& to,
                    bool bounds, bool mark, RasterPassResult& out) {
  using avx2::Lanes8;
  const bool obstacles = mark && to.obstacles;
  if (bounds && obstacles) avx2::pass<Lanes8, true, true, true>(xyz, n, s, to, out);
  else if (bounds && mark) avx2::pass<Lanes8, true, true, false>(xyz, n, s, to, out);
  else if (bounds) avx2::pass<Lanes8, true, false, false>(xyz, n, s, to, out);
  else if (obstacles) avx2::pass<Lanes8, false, true, true>(xyz, n, s, to, out);
  else if (mark) avx2::pass<Lanes8, false, true, false>(xyz, n, s, to, out);
  else avx2::pass<Lanes8, false, false, false>(xyz, n, s, to, out);
}

}  // namespace gppc::detail
