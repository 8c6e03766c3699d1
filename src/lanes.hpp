// Four floats as one SIMD register, through GCC's portable vector extension: SSE on x86-64
// without -march flags, NEON on ARM. The matcher scores template cells and the projection
// transforms points four at a time with it.
#pragma once

#include <cstdint>
#include <cstring>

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

}  // namespace gppc::detail
