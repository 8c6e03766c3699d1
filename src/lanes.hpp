// Four floats as one SIMD register, through GCC's portable vector extension: SSE on x86-64
// without -march flags, NEON on ARM. The matcher scores template cells and the projection
// classifies and rasterizes points four at a time with it.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>
#include <vector>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace gppc::detail {

constexpr int kLanes = 4;
using Lanes = float __attribute__((vector_size(16)));
using LaneMask = int __attribute__((vector_size(16)));  // a comparison's result: -1 true, 0 false

inline Lanes loadLanes(const float* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline Lanes broadcast(float x) { return Lanes{x, x, x, x}; }
inline float sumOfLanes(Lanes v) { return (v[0] + v[1]) + (v[2] + v[3]); }
/// max(v, 0) lane by lane, without a branch (maxps).
inline Lanes positivePart(Lanes v) {
  const Lanes zero{};
  return v > zero ? v : zero;
}
inline Lanes absOf(Lanes v) { return v < Lanes{} ? -v : v; }
inline Lanes maxOf(Lanes a, Lanes b) { return a < b ? b : a; }  // std::max's choice, maxps
/// floor(x) of each lane as an integer, for |x| < 2^31 (std::floor's value: truncated toward
/// zero, less one where that is above x).
inline LaneMask floorOfLanes(Lanes x) {
  const LaneMask i = __builtin_convertvector(x, LaneMask);
  return i + (__builtin_convertvector(i, Lanes) > x);  // a true comparison is -1
}
/// roundHalfAway() (rounding.hpp) of each lane, for |v| < 2^23: v less its truncation is exact
/// there, in float as in double.
inline LaneMask roundLanes(Lanes v) {
  const LaneMask i = __builtin_convertvector(v, LaneMask);
  const Lanes f = v - __builtin_convertvector(i, Lanes);
  return i - (f >= 0.5f) + (f <= -0.5f);  // a true comparison is -1
}
/// The square root of each lane (sqrtps), correctly rounded as std::sqrt.
inline Lanes sqrtOfLanes(Lanes v) {
#if defined(__SSE2__)
  return reinterpret_cast<Lanes>(_mm_sqrt_ps(reinterpret_cast<__m128>(v)));
#else
  for (int j = 0; j < kLanes; ++j) v[j] = std::sqrt(v[j]);
  return v;
#endif
}
/// Bit j set where lane j of a comparison's result is true.
inline int laneBits(LaneMask m) {
#if defined(__SSE2__)
  return _mm_movemask_ps(reinterpret_cast<__m128>(m));  // one instruction, not four extracts
#else
  return (m[0] & 1) | (m[1] & 2) | (m[2] & 4) | (m[3] & 8);
#endif
}

/// Four packed 3D points (twelve floats from `xyz`) as their x, y and z lanes.
inline void loadPoints(const float* xyz, Lanes& x, Lanes& y, Lanes& z) {
  const Lanes a = loadLanes(xyz), b = loadLanes(xyz + 4), c = loadLanes(xyz + 8);
  // a = x0 y0 z0 x1, b = y1 z1 x2 y2, c = z2 x3 y3 z3. Every shuffle takes its first two lanes
  // from one vector and its last two from the other, the form one shufps does (seven in all;
  // other forms went through the general-purpose registers, a lane at a time).
  x = __builtin_shuffle(a, __builtin_shuffle(b, c, LaneMask{2, 2, 5, 5}), LaneMask{0, 3, 4, 6});
  y = __builtin_shuffle(__builtin_shuffle(a, b, LaneMask{1, 1, 4, 4}),
                        __builtin_shuffle(b, c, LaneMask{3, 3, 6, 6}), LaneMask{0, 2, 4, 6});
  z = __builtin_shuffle(__builtin_shuffle(a, b, LaneMask{2, 2, 5, 5}), c, LaneMask{0, 2, 4, 7});
}
/// Calls visit(x, y, z, first) for every four of the n packed points at `xyz` (x y z each), in
/// order, `first` the index of the block's first point; the last block is padded with NaN
/// points, which no ordered comparison keeps.
template <class Visit>
void forEachFourPoints(const float* xyz, std::size_t n, Visit&& visit) {
  std::size_t k = 0;
  Lanes x, y, z;
  for (; k + kLanes <= n; k += kLanes) {
    loadPoints(xyz + 3 * k, x, y, z);
    visit(x, y, z, k);
  }
  if (k == n) return;
  std::array<float, 3 * kLanes> tail;
  tail.fill(std::numeric_limits<float>::quiet_NaN());
  std::copy(xyz + 3 * k, xyz + 3 * n, tail.begin());
  loadPoints(tail.data(), x, y, z);
  visit(x, y, z, k);
}
/// True lanes where x, y and z are all finite (x * 0 is 0 for a finite x, NaN otherwise).
inline LaneMask finiteLanes(Lanes x, Lanes y, Lanes z) {
  return (x * 0.0f + (y * 0.0f + z * 0.0f)) == Lanes{};
}

/// Eight 16-bit integers as one SIMD register: the matcher's first pass sums whole units of
/// its score eight cells at a time (twice the cells of Lanes in the same register, and half
/// the bytes of the grid read per cell).
constexpr int kWideLanes = 8;
using WideLanes = std::int16_t __attribute__((vector_size(16)));

inline WideLanes loadWide(const std::int16_t* p) {
  WideLanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline WideLanes maxOf(WideLanes a, WideLanes b) { return a > b ? a : b; }  // pmaxsw
inline int sumOfWide(WideLanes v) {
  int s = 0;
  for (int i = 0; i < kWideLanes; ++i) s += v[i];
  return s;
}

/// Sixteen bytes as one SIMD register: the matcher's passes over a level's cell states and
/// the grid's byte layers, sixteen cells at a time.
constexpr int kByteLanes = 16;
using Bytes = std::uint8_t __attribute__((vector_size(16)));
/// Eight bytes, widened to WideLanes by __builtin_convertvector.
using HalfBytes = std::uint8_t __attribute__((vector_size(8)));

inline Bytes loadBytes(const std::uint8_t* p) {
  Bytes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void storeBytes(std::uint8_t* p, Bytes v) { std::memcpy(p, &v, sizeof v); }
/// A comparison's result on Bytes: -1 true, 0 false, as signed chars.
using ByteMask = signed char __attribute__((vector_size(16)));
/// 1 in each lane where m is true, else 0.
inline Bytes onesWhere(ByteMask m) {
  Bytes r;
  std::memcpy(&r, &m, sizeof r);
  return r & 1;
}
/// 1 in each lane where v's is not zero, else 0 (a byte layer read as flags, whatever value
/// a grid built by hand stores for true).
inline Bytes nonZero(Bytes v) { return onesWhere(v != Bytes{}); }
/// 1 in each lane where v's is x, else 0.
inline Bytes onesWhereEqual(Bytes v, std::uint8_t x) { return onesWhere(v == x); }
/// Whether any lane of a 16-byte vector (Bytes, WideLanes, a comparison's mask) is not zero.
template <class V>
inline bool anyLane(V v) {
  static_assert(sizeof(V) == 16);
  std::uint64_t half[2];
  std::memcpy(half, &v, sizeof half);
  return (half[0] | half[1]) != 0;
}
inline WideLanes widen(const std::uint8_t* p) {
  HalfBytes v;
  std::memcpy(&v, p, sizeof v);
  return __builtin_convertvector(v, WideLanes);
}

/// v resized to n elements, every one `value`, sixteen bytes a store. std::vector's assign
/// stores element by element (GCC does not vectorize the loop at -O2): on the matcher's levels
/// 0.5 M instructions in 3 paper16 frames (94.0 -> 93.5 M). Elements beyond v's old size are value-initialised
/// first (by resize), so a buffer kept from frame to frame pays that only when it grows.
template <class T>
void assignFilled(std::vector<T>& v, std::size_t n, T value) {
  static_assert(std::is_trivially_copyable_v<T> && 16 % sizeof(T) == 0);
  v.resize(n);
  constexpr std::size_t kPer = 16 / sizeof(T);
  T block[kPer];
  for (std::size_t j = 0; j < kPer; ++j) block[j] = value;
  T* p = v.data();
  std::size_t i = 0;
  for (; i + kPer <= n; i += kPer) std::memcpy(p + i, block, sizeof block);
  for (; i < n; ++i) p[i] = value;
}

}  // namespace gppc::detail
