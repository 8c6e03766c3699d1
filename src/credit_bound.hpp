// The credit bound of the matcher's template skip (coarseSearch() in body_matcher.cpp), apart so
// that a test can hold it against brute force and against the matcher's own scores.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace gppc::detail {

/// The most a template of n body cells, none of which expects a height above `top`, can score
/// over occupied cells of the given heights [mm], before its shape factor (at most 1) and with
/// no other cell known: a cell at or below `top` earns at most 1 (score_units units), one h mm
/// above it score_units - min(h, credit_units) units (its height credit, less a unit a
/// millimetre), and x cells' sum is normalised by sqrt(n max(x, min_share n)). The best x cells
/// for every x: within a run of equal credits the bound is largest at the run's ends, or where
/// x reaches min_share n (below it the bound grows with x; with the matcher's credits, half a
/// cell's at least, that point never is the largest, but the bound holds for any credits).
/// at_or_below[h + 1] counts the cells no higher than h, for h up to top + credit_units - 1
/// (< bins); `cells` counts them all. Stops once the bound reaches `bar`, and returns it then.
inline float creditBound(const int* at_or_below, int bins, int cells, int top, float n, float min_share,
                         int score_units, int credit_units,
                         float bar = std::numeric_limits<float>::infinity()) {
  const auto cellsUpTo = [&](int h) { return static_cast<float>(at_or_below[std::min(h, bins - 1) + 1]); };
  const float min_known = min_share * n;
  const auto boundAt = [&](float s, float x) { return s / std::sqrt(n * std::max(x, min_known)); };
  float sum = cellsUpTo(top), counted = sum;  // full credit
  float best = counted > 0.0f ? boundAt(sum, counted) : 0.0f;
  for (int above = 1; above <= credit_units && best < bar; ++above) {
    const float c = static_cast<float>(score_units - above) / static_cast<float>(score_units);
    const float k = above < credit_units ? cellsUpTo(top + above) - cellsUpTo(top + above - 1)
                                         : static_cast<float>(cells) - cellsUpTo(top + above - 1);
    if (k == 0.0f) continue;
    if (counted < min_known && counted + k > min_known)
      best = std::max(best, boundAt(sum + c * (min_known - counted), min_known));
    sum += c * k, counted += k;
    best = std::max(best, boundAt(sum, counted));
  }
  return best;
}

}  // namespace gppc::detail
