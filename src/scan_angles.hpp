// Elevation bins and azimuth columns of a scan's returns (scan_surface.cpp's organizeScan()).
//
// Each return needs two arc tangents, and the library's (float atan2f, hypotf) took most of the
// time of sorting a 128-beam scan: about 100 ns a return with the 64-bit divisions of the
// column wrap. Here a polynomial arc tangent gives the bin or column, four returns at a time
// in float lanes, and the library's answer is computed only where the polynomial's value lies
// so close to a bin's edge that the two could round differently: the bins and columns are the
// library formula's, exactly.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>

#include "lanes.hpp"

namespace gppc::detail {

/// atan2(y, x) of each lane, for (x, y) != (0, 0): the odd polynomial of Abramowitz and Stegun
/// 4.4.49 on [0, 1] (their bound 2e-8) and the octant symmetries, in float arithmetic: within
/// 4e-7 rad (float rounding, half an ulp of pi among it; the tests measure it). Signed zeros as atan2: y = -0 gives -pi for
/// x < 0. Estrin's form: a few products deep instead of Horner's eight (no FMA without -march).
inline Lanes approxAtan2(Lanes y, Lanes x) {
  const Lanes ax = absOf(x), ay = absOf(y);
  const Lanes t = (ay < ax ? ay : ax) / (ax < ay ? ay : ax);  // std::min / std::max
  const Lanes s = t * t, s2 = s * s, s4 = s2 * s2;
  const Lanes p01 = 0.9999993329f - 0.3332985605f * s, p23 = 0.1994653599f - 0.1390853351f * s;
  const Lanes p45 = 0.0964200441f - 0.0559098861f * s, p67 = 0.0218612288f - 0.0040540580f * s;
  Lanes a = t * ((p01 + p23 * s2) + (p45 + p67 * s2) * s4);
  a = ay > ax ? static_cast<float>(M_PI_2) - a : a;
  a = x < Lanes{} ? static_cast<float>(M_PI) - a : a;
  // y's sign on a >= 0 (std::signbit(y) ? -a : a, which GCC folds to a select that keeps +0).
  const LaneMask sign = reinterpret_cast<LaneMask>(y) & std::numeric_limits<int>::min();
  return reinterpret_cast<Lanes>(reinterpret_cast<LaneMask>(a) | sign);
}

/// How far from a rounding edge (a half-integer) an elevation bin's value must be for its
/// rounding to be the library formula's [bins]. The float angle differs from the library's
/// atan2f by at most 6e-7 rad (4e-7 of the polynomial in float, 1.2e-7 for one ulp of atan2f
/// near pi/2, 6e-8 for hypotf's and the float distance's rounding): 1.7e-3 of a 0.02 deg bin;
/// the value's three float roundings and its two rounded constants (under 9001) add 2e-3.
constexpr float kBinEdgeMargin = 0.01f;

/// The same for an azimuth column [columns], in a scan of `columns` columns: the angle's 4e-7
/// rad and one ulp of atan2f at pi (2.4e-7) are 1.0e-7 columns a column, and the value's two
/// float roundings and its rounded 1 / step (under columns / 2 + 1) 0.9e-7 more: 0.01 and
/// twice those.
inline float columnEdgeMargin(int columns) { return 0.01f + 4e-7f * static_cast<float>(columns); }

/// Lanes where v lies within `margin` of a half-integer, for |v| < 2^23.
inline LaneMask nearEdgeLanes(Lanes v, float margin) {
  const Lanes f = absOf(v - __builtin_convertvector(__builtin_convertvector(v, LaneMask), Lanes));  // in [0, 1)
  return absOf(f - 0.5f) < margin;
}

/// The library formula of elevationLanes(): lround((el + 90) / bin_deg) clamped to [0, bins),
/// with el the elevation of (x, y, z) in degrees as std::atan2(z, std::hypot(x, y)) gives it
/// for float coordinates.
inline int libraryElevationBin(float x, float y, float z, float bin_deg, int bins) {
  const long b = std::lround((std::atan2(z, std::hypot(x, y)) * 180.0 / M_PI + 90.0) / bin_deg);
  return static_cast<int>(std::clamp(b, 0L, static_cast<long>(bins - 1)));
}

/// The library formula of azimuthLanes(): lround(a / step - phase) modulo columns, with
/// a = std::atan2(y, x) for float coordinates.
inline int libraryAzimuthColumn(float x, float y, double step, double phase, int columns) {
  const long k = std::lround(std::atan2(y, x) / step - phase);
  return static_cast<int>(((k % columns) + columns) % columns);
}

/// Four returns' bins or columns from the polynomial, and the lanes whose value lies too near
/// a rounding edge for it (their `value` is not the formula's: the caller takes the library's).
struct AngleLanes {
  LaneMask value;
  int edge_bits;  // bit j: lane j is near an edge
};

/// The value libraryElevationBin() rounds, (el + 90) / bin_deg, of four finite returns, from
/// the polynomial; 0.5 (an edge) where the distance from the axis cannot be taken in float
/// (its square underflows or overflows: the origin among them).
inline Lanes elevationValues(Lanes x, Lanes y, Lanes z, float bin_deg) {
  const Lanes r = sqrtOfLanes(x * x + y * y);
  const LaneMask usable = (r >= 1e-18f) & (r <= 1e18f);
  const Lanes v = (approxAtan2(z, r) * static_cast<float>(180.0 / M_PI) + 90.0f) * static_cast<float>(1.0 / bin_deg);
  return usable ? v : Lanes{} + 0.5f;
}

/// The elevation bins of four returns (finite ones: other lanes are garbage), as
/// libraryElevationBin().
inline AngleLanes elevationLanes(Lanes x, Lanes y, Lanes z, float bin_deg, int bins) {
  const Lanes v = elevationValues(x, y, z, bin_deg);
  LaneMask b = roundLanes(v);
  b = b < 0 ? LaneMask{} : b;
  b = b > bins - 1 ? LaneMask{} + (bins - 1) : b;
  return {b, laneBits(nearEdgeLanes(v, kBinEdgeMargin))};
}

/// The value libraryAzimuthColumn() rounds, a / step - phase, of four finite returns, from the
/// polynomial (inv_step = 1 / step in float); 0.5 (an edge) at the origin.
inline Lanes azimuthValues(Lanes x, Lanes y, float inv_step, float phase) {
  const LaneMask origin = (x == Lanes{}) & (y == Lanes{});
  const Lanes v = approxAtan2(y, x) * inv_step - phase;
  return origin ? Lanes{} + 0.5f : v;
}

/// The azimuth columns of four returns (finite ones) in a scan of `columns` columns (at most
/// 100000) of `step` rad whose centres are at (k + phase) step, |phase| <= 1/2, as
/// libraryAzimuthColumn().
inline AngleLanes azimuthLanes(Lanes x, Lanes y, float inv_step, float phase, int columns) {
  const Lanes v = azimuthValues(x, y, inv_step, phase);
  // |a| <= pi and |phase| <= 1/2 put k within two columns of [-columns / 2, columns / 2]: one
  // add wraps it.
  LaneMask k = roundLanes(v);
  k = k < 0 ? k + columns : k;
  k = k >= columns ? k - columns : k;
  return {k, laneBits(nearEdgeLanes(v, columnEdgeMargin(columns)))};
}

/// Calls use(i, bin) for each finite return i of the n packed ones at `xyz` (x y z each), in
/// order, with its libraryElevationBin().
template <class Use>
void forEachElevationBin(const float* xyz, std::size_t n, float bin_deg, int bins, Use&& use) {
  forEachFourPoints(xyz, n, [&](Lanes x, Lanes y, Lanes z, std::size_t first) {
    const int finite = laneBits(finiteLanes(x, y, z));
    if (finite == 0) return;
    const AngleLanes a = elevationLanes(x, y, z, bin_deg, bins);
    for (int j = 0; j < kLanes; ++j)
      if (finite >> j & 1)
        use(first + static_cast<std::size_t>(j),
            a.edge_bits >> j & 1 ? libraryElevationBin(x[j], y[j], z[j], bin_deg, bins) : a.value[j]);
  });
}

/// Calls use(i, column) for each return i of the n packed ones at `xyz` for which keep(i)
/// (finite ones only), in order, with its libraryAzimuthColumn() (see azimuthLanes()).
template <class Keep, class Use>
void forEachAzimuthColumn(const float* xyz, std::size_t n, double step, double phase, int columns, Keep&& keep,
                          Use&& use) {
  const float inv_step = static_cast<float>(1.0 / step), phase_f = static_cast<float>(phase);
  forEachFourPoints(xyz, n, [&](Lanes x, Lanes y, Lanes, std::size_t first) {
    int kept = 0;
    for (int j = 0; j < kLanes; ++j)
      if (first + static_cast<std::size_t>(j) < n && keep(first + static_cast<std::size_t>(j))) kept |= 1 << j;
    if (kept == 0) return;
    const AngleLanes a = azimuthLanes(x, y, inv_step, phase_f, columns);
    for (int j = 0; j < kLanes; ++j)
      if (kept >> j & 1)
        use(first + static_cast<std::size_t>(j),
            a.edge_bits >> j & 1 ? libraryAzimuthColumn(x[j], y[j], step, phase, columns) : a.value[j]);
  });
}

}  // namespace gppc::detail
