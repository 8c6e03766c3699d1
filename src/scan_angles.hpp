// Elevation bins and azimuth columns of a scan's returns (scan_surface.cpp's organizeScan()).
//
// Each return needs two arc tangents, and the library's (float atan2f, hypotf) took most of the
// time of sorting a 128-beam scan: about 100 ns a return with the 64-bit divisions of the
// column wrap. Here a polynomial arc tangent gives the bin or column, and the library's answer
// is computed only where the polynomial's value lies so close to a bin's edge that the two
// could round differently: the bins and columns are the library formula's, exactly.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "rounding.hpp"

namespace gppc::detail {

/// atan2(y, x) for (x, y) != (0, 0), within 4e-8 rad: the odd polynomial of Abramowitz and
/// Stegun 4.4.49 on [0, 1] (their bound 2e-8; 3.8e-8 with the printed coefficients) and the
/// octant symmetries, which add only double rounding. Signed zeros as atan2: y = -0 gives -pi
/// for x < 0.
inline double approxAtan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double t = std::min(ax, ay) / std::max(ax, ay);
  // In Estrin's form: a few products deep instead of Horner's eight (no FMA without -march).
  const double s = t * t, s2 = s * s, s4 = s2 * s2;
  const double p01 = 0.9999993329 - 0.3332985605 * s, p23 = 0.1994653599 - 0.1390853351 * s;
  const double p45 = 0.0964200441 - 0.0559098861 * s, p67 = 0.0218612288 - 0.0040540580 * s;
  double a = t * ((p01 + p23 * s2) + (p45 + p67 * s2) * s4);
  if (ay > ax) a = M_PI_2 - a;
  if (x < 0.0) a = M_PI - a;
  return std::signbit(y) ? -a : a;
}

/// Two doubles as one SIMD register (SSE2 without -march flags): a pair of returns' arc
/// tangents at once, half the arithmetic of sorting a scan.
using Double2 = double __attribute__((vector_size(16)));
using Long2 = long __attribute__((vector_size(16)));  // a comparison's result, -1 true

/// approxAtan2() of two pairs (y, x), lane by lane the scalar's operations in the same order, so
/// each lane is the scalar's value to the bit (no FMA without -march flags).
inline Double2 approxAtan2(Double2 y, Double2 x) {
  Long2 xb, yb;
  std::memcpy(&xb, &x, sizeof xb);
  std::memcpy(&yb, &y, sizeof yb);
  const Long2 magnitude = Long2{} + 0x7FFFFFFFFFFFFFFFL;  // all but the sign bit: std::abs
  const Long2 axb = xb & magnitude, ayb = yb & magnitude;
  Double2 ax, ay;
  std::memcpy(&ax, &axb, sizeof ax);
  std::memcpy(&ay, &ayb, sizeof ay);
  const Double2 t = (ay < ax ? ay : ax) / (ax < ay ? ay : ax);  // std::min / std::max
  const Double2 s = t * t, s2 = s * s, s4 = s2 * s2;
  const Double2 p01 = 0.9999993329 - 0.3332985605 * s, p23 = 0.1994653599 - 0.1390853351 * s;
  const Double2 p45 = 0.0964200441 - 0.0559098861 * s, p67 = 0.0218612288 - 0.0040540580 * s;
  Double2 a = t * ((p01 + p23 * s2) + (p45 + p67 * s2) * s4);
  a = ay > ax ? M_PI_2 - a : a;
  a = x < 0.0 ? M_PI - a : a;
  return yb < 0 ? -a : a;  // std::signbit(y)
}

/// How far from a rounding edge (a half-integer) the approximate value must be for its rounding
/// to be the exact value's [units of the rounded quantity]. The approximate angle differs from
/// the float one by at most 2e-7 rad (4e-8 of the polynomial, 1.2e-7 for one ulp of atan2f near
/// pi/2, 3e-8 for hypotf's rounding): 6e-4 of an elevation bin of 0.02 deg, and 0.3 of this
/// margin for a column of a 100,000-column scan (organizeScan's limit).
constexpr double kEdgeMargin = 0.01;

inline bool nearEdge(double v) {
  const double f = std::abs(v - static_cast<double>(static_cast<long>(v)));  // in [0, 1)
  return std::abs(f - 0.5) < kEdgeMargin;
}

/// elevationBin() from the polynomial's arc tangent `approx` of (z, r), r the double distance
/// from the axis (ignored at the origin, which has no elevation: 0.5, an edge, sends it to the
/// library's formula).
inline int elevationBinFrom(double approx, double r, float x, float y, float z, float bin_deg, int bins) {
  const double v = r > 0.0 || z != 0.0 ? (approx * (180.0 / M_PI) + 90.0) * (1.0 / bin_deg) : 0.5;
  const long b = nearEdge(v) ? std::lround((std::atan2(z, std::hypot(x, y)) * 180.0 / M_PI + 90.0) / bin_deg)
                             : roundHalfAway(v);
  return static_cast<int>(std::clamp(b, 0L, static_cast<long>(bins - 1)));
}

/// lround((el + 90) / bin_deg) clamped to [0, bins), with el the elevation of (x, y, z) in
/// degrees as std::atan2(z, std::hypot(x, y)) gives it for float coordinates.
inline int elevationBin(float x, float y, float z, float bin_deg, int bins) {
  const double r = std::sqrt(static_cast<double>(x) * x + static_cast<double>(y) * y);
  return elevationBinFrom(r > 0.0 || z != 0.0 ? approxAtan2(z, r) : 0.0, r, x, y, z, bin_deg, bins);
}

/// elevationBin() of two returns p and q (x, y, z each), their arc tangents as one pair; -1 for
/// one that is not `valid` (not finite: its lane is worked out but not rounded).
inline std::array<int, 2> elevationBins(const float* p, const float* q, std::array<bool, 2> valid, float bin_deg,
                                        int bins) {
  const double rp = std::sqrt(static_cast<double>(p[0]) * p[0] + static_cast<double>(p[1]) * p[1]);
  const double rq = std::sqrt(static_cast<double>(q[0]) * q[0] + static_cast<double>(q[1]) * q[1]);
  const Double2 a = approxAtan2(Double2{p[2], q[2]}, Double2{rp, rq});
  return {valid[0] ? elevationBinFrom(a[0], rp, p[0], p[1], p[2], bin_deg, bins) : -1,
          valid[1] ? elevationBinFrom(a[1], rq, q[0], q[1], q[2], bin_deg, bins) : -1};
}

/// azimuthColumn() from the polynomial's arc tangent `approx` of (y, x) (ignored at the origin).
inline int azimuthColumnFrom(double approx, float x, float y, double step, double phase, int columns) {
  const double v = x != 0.0f || y != 0.0f ? approx * (1.0 / step) - phase : 0.5;
  long k = nearEdge(v) ? std::lround(std::atan2(y, x) / step - phase) : roundHalfAway(v);
  // |a| <= pi and |phase| <= 1/2 put k within a column of [-columns / 2, columns / 2]: one add
  // or subtract wraps it, not two 64-bit divisions.
  if (k < 0) k += columns;
  if (k >= columns) k -= columns;
  if (k < 0 || k >= columns) k = ((k % columns) + columns) % columns;
  return static_cast<int>(k);
}

/// The column of azimuth a = std::atan2(y, x) (float) in a scan of `columns` columns of `step`
/// rad whose centres are at (k + phase) step: lround(a / step - phase) modulo columns.
inline int azimuthColumn(float x, float y, double step, double phase, int columns) {
  return azimuthColumnFrom(x != 0.0f || y != 0.0f ? approxAtan2(y, x) : 0.0, x, y, step, phase, columns);
}

/// azimuthColumn() of two returns p and q (x, y each), their arc tangents as one pair; -1 for
/// one that is not `valid`.
inline std::array<int, 2> azimuthColumns(const float* p, const float* q, std::array<bool, 2> valid, double step,
                                         double phase, int columns) {
  const Double2 a = approxAtan2(Double2{p[1], q[1]}, Double2{p[0], q[0]});
  return {valid[0] ? azimuthColumnFrom(a[0], p[0], p[1], step, phase, columns) : -1,
          valid[1] ? azimuthColumnFrom(a[1], q[0], q[1], step, phase, columns) : -1};
}

}  // namespace gppc::detail
