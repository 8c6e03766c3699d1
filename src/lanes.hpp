// Four floats as one SIMD register, through GCC's portable vector extension: SSE on x86-64
// without -march flags, NEON on ARM. The matcher scores template cells and the projection
// transforms points four at a time with it.
#pragma once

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

}  // namespace gppc::detail
