// Rounding for the per-point and per-cell loops.
#pragma once

namespace gppc::detail {

/// std::lround inline: the nearest integer, halves away from zero, for |x| < 2^52 (where x less
/// its truncation is exact). std::lround is a call into libm, as it must set errno on overflow:
/// a scan's surface fill and the matcher's shadow rays round two coordinates a step.
inline long roundHalfAway(double x) {
  long i = static_cast<long>(x);
  const double f = x - static_cast<double>(i);
  if (f >= 0.5) ++i;
  else if (f <= -0.5) --i;
  return i;
}

/// std::floor to an integer without the libm call (SSE2 has no floor instruction): truncate,
/// then step down where that rounded up. Exact wherever the truncation is defined.
inline long floorToLong(float x) {
  const long i = static_cast<long>(x);
  return i - (x < static_cast<float>(i) ? 1 : 0);
}

}  // namespace gppc::detail
