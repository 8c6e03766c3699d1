// The scan's elevation bins and azimuth columns by polynomial arc tangent in float lanes
// (src/scan_angles.hpp) against the library formulas they replace: the same bin and column
// for every return, those on a bin's edge included.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "rounding.hpp"
#include "scan_angles.hpp"

namespace {

using gppc::detail::Lanes;
using gppc::detail::LaneMask;

constexpr float kBinDeg = 0.02f;  // scan_surface.cpp's bin
constexpr int kBins = 9001;

// The formulas organizeScan() must reproduce, written out here apart from the header's.
int libraryBin(float x, float y, float z) {
  const double el = std::atan2(z, std::hypot(x, y)) * 180.0 / M_PI;
  return std::clamp(static_cast<int>(std::lround((el + 90.0) / kBinDeg)), 0, kBins - 1);
}

int libraryColumn(float x, float y, double step, double phase, int columns) {
  const double a = std::atan2(y, x);
  return static_cast<int>(((std::lround(a / step - phase) % columns) + columns) % columns);
}

using Point = std::array<float, 3>;

bool finite(const Point& p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

// Every return's bin through the four-lane pass; -1 for those it skips (not finite).
std::vector<int> binsOf(const std::vector<Point>& points) {
  std::vector<int> bin(points.size(), -1);
  gppc::detail::forEachElevationBin(points.data()->data(), points.size(), kBinDeg, kBins,
                                    [&](std::size_t i, int b) { bin.at(i) = b; });
  return bin;
}

std::vector<int> columnsOf(const std::vector<Point>& points, double step, double phase, int columns) {
  std::vector<int> column(points.size(), -1);
  gppc::detail::forEachAzimuthColumn(
      points.data()->data(), points.size(), step, phase, columns, [&](std::size_t i) { return finite(points[i]); },
      [&](std::size_t i, int k) { column.at(i) = k; });
  return column;
}

// A return whose elevation lies within float rounding of a bin's edge (a uniform 128-beam
// model's every other beam lies so), at any azimuth and range.
Point onBinEdge(std::mt19937& rng) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  const int k = static_cast<int>(unit(rng) * 9000.0f);
  const double el = ((k + 0.5) * static_cast<double>(kBinDeg) - 90.0) * M_PI / 180.0;
  const double az = 2.0 * M_PI * unit(rng), range = 0.5 + 80.0 * unit(rng);
  return {static_cast<float>(range * std::cos(el) * std::cos(az)), static_cast<float>(range * std::cos(el) * std::sin(az)),
          static_cast<float>(range * std::sin(el))};
}

}  // namespace

TEST(ScanAngles, RoundingIsLround) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> wide(-1e6, 1e6);
  for (double x : {0.0, -0.0, 0.5, -0.5, 1.5, -1.5, 2.5, 0.49999999999999994, -0.49999999999999994,
                   4503599627370495.5, 1e-300, -2.5000000000000004})
    EXPECT_EQ(gppc::detail::roundHalfAway(x), std::lround(x)) << x;
  for (int i = 0; i < 100000; ++i) {
    const double x = wide(rng) * (i % 2 ? 1.0 : 1e-3);
    ASSERT_EQ(gppc::detail::roundHalfAway(x), std::lround(x)) << x;
  }
  // The lanes' rounding, halves and their neighbours included, below 2^23.
  std::uniform_real_distribution<float> lane(-8e6f, 8e6f);
  for (int i = 0; i < 100000; ++i) {
    const float h = std::round(lane(rng) * (i % 3 ? 1.0f : 1e-4f)) + 0.5f;
    const Lanes v{h, std::nextafter(h, 0.0f), std::nextafter(h, 1e9f), lane(rng)};
    const LaneMask r = gppc::detail::roundLanes(v);
    for (int j = 0; j < 4; ++j) ASSERT_EQ(r[j], std::lround(v[j])) << v[j];
  }
}

TEST(ScanAngles, ArcTangentIsWithin4e7Rad) {
  double worst = 0.0;
  for (int i = 0; i <= 200000; ++i) {
    const double a = -M_PI + 2.0 * M_PI * i / 200000.0;
    for (const double r : {1e-3, 1.0, 80.0}) {
      const float x = static_cast<float>(r * std::cos(a)), y = static_cast<float>(r * std::sin(a));
      const Lanes got = gppc::detail::approxAtan2(Lanes{y, -x, -y, x}, Lanes{x, y, -x, -y});
      const std::array<double, 4> want = {std::atan2(double(y), double(x)), std::atan2(-double(x), double(y)),
                                          std::atan2(-double(y), -double(x)), std::atan2(double(x), -double(y))};
      for (int j = 0; j < 4; ++j) worst = std::max(worst, std::abs(got[j] - want[static_cast<std::size_t>(j)]));
    }
  }
  EXPECT_LT(worst, 4e-7);  // half a float ulp of pi is 1.2e-7 of it
  EXPECT_GT(worst, 1e-9);  // an approximation, so that the exact fallback is needed at edges
  // Axes (exact but for pi's rounding) and diagonals, signed zeros as atan2.
  for (const float x : {1.0f, -1.0f, 0.0f, -0.0f})
    for (const float y : {1.0f, -1.0f, 0.0f, -0.0f}) {
      if (x == 0.0f && y == 0.0f) continue;
      const float got = gppc::detail::approxAtan2(gppc::detail::broadcast(y), gppc::detail::broadcast(x))[0];
      EXPECT_NEAR(got, std::atan2(y, x), x * y == 0.0f ? 1e-7 : 3e-7) << x << " " << y;
      EXPECT_EQ(std::signbit(got), std::signbit(std::atan2(y, x))) << x << " " << y;
    }
}

// The margins hold with room to spare: the lanes' values lie within half of them of the
// library's (atan2f and hypotf, then double), on the widest scan organizeScan() accepts too.
TEST(ScanAngles, ValuesLieWithinHalfTheirEdgeMargins) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<float> coordinate(-80.0f, 80.0f), unit(0.0f, 1.0f);
  double worst_bin = 0.0;
  for (int i = 0; i < 400000; ++i) {
    const Point p = i % 2 ? onBinEdge(rng) : Point{coordinate(rng), coordinate(rng), coordinate(rng)};
    const double want = (std::atan2(p[2], std::hypot(p[0], p[1])) * 180.0 / M_PI + 90.0) / kBinDeg;
    const float got = gppc::detail::elevationValues(gppc::detail::broadcast(p[0]), gppc::detail::broadcast(p[1]), gppc::detail::broadcast(p[2]), kBinDeg)[0];
    worst_bin = std::max(worst_bin, std::abs(got - want));
  }
  EXPECT_LT(worst_bin, 0.5 * gppc::detail::kBinEdgeMargin);
  for (const int columns : {1024, 2048, 100000}) {
    const double step = 2.0 * M_PI / columns, phase = unit(rng) - 0.5;
    const float inv_step = static_cast<float>(1.0 / step), phase_f = static_cast<float>(phase);
    double worst = 0.0;
    for (int i = 0; i < 200000; ++i) {
      const float x = coordinate(rng), y = coordinate(rng);
      const double want = std::atan2(y, x) / step - phase;
      worst = std::max(worst, std::abs(gppc::detail::azimuthValues(gppc::detail::broadcast(x), gppc::detail::broadcast(y), inv_step, phase_f)[0] - want));
    }
    EXPECT_LT(worst, 0.5 * gppc::detail::columnEdgeMargin(columns)) << columns << " columns";
  }
}

TEST(ScanAngles, ElevationBinsAreTheLibraryFormulas) {
  std::mt19937 rng(20261220);
  std::uniform_real_distribution<float> coordinate(-60.0f, 60.0f);
  std::vector<Point> points;
  for (int i = 0; i < 300000; ++i) points.push_back({coordinate(rng), coordinate(rng), coordinate(rng)});
  for (int i = 0; i < 300000; ++i) points.push_back(onBinEdge(rng));
  // Straight up and down, the origin, and coordinates whose squares underflow or overflow.
  for (const Point& p : std::vector<Point>{{0, 0, 1}, {0, 0, -1}, {0, 0, 0}, {1e-30f, -2e-30f, 3e-30f},
                                           {1e-30f, 0, 5}, {3e20f, -1e20f, 2e20f}, {1e30f, 1e30f, 1}})
    points.push_back(p);
  const std::vector<int> bin = binsOf(points);
  int wrong = 0, at_edge = 0;
  for (std::size_t i = 0; i < points.size(); ++i) wrong += bin[i] != libraryBin(points[i][0], points[i][1], points[i][2]);
  for (std::size_t i = 0; i + 4 <= points.size(); i += 4) {
    Lanes x, y, z;
    gppc::detail::loadPoints(points[i].data(), x, y, z);
    at_edge += __builtin_popcount(static_cast<unsigned>(gppc::detail::elevationLanes(x, y, z, kBinDeg, kBins).edge_bits));
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(at_edge, 200000);  // the library's fallback was taken
}

TEST(ScanAngles, AzimuthColumnsAreTheLibraryFormulas) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<float> coordinate(-60.0f, 60.0f), unit(0.0f, 1.0f);
  int wrong = 0, at_edge = 0, cases = 0;
  for (const int firings : {512, 1024, 1800, 2048, 4096, 100000}) {
    // A median gap a little off 2 pi / columns, as organizeScan() measures it, and a phase.
    const double step = 2.0 * M_PI / firings * (1.0 + 1e-4 * (unit(rng) - 0.5));
    const int columns = static_cast<int>(std::lround(2.0 * M_PI / step));
    const double phase = unit(rng) - 0.5;
    std::vector<Point> points;
    for (int i = 0; i < 100000; ++i) points.push_back({coordinate(rng), coordinate(rng), 0.0f});
    for (int i = 0; i < 50000; ++i) {  // on the columns' edges, within float rounding
      const double a = (std::floor(unit(rng) * columns) - columns / 2 + 0.5 + phase) * step;
      const double range = 0.5 + 80.0 * unit(rng);
      points.push_back({static_cast<float>(range * std::cos(a)), static_cast<float>(range * std::sin(a)), 0.0f});
    }
    for (const float y : {0.0f, -0.0f}) points.push_back({-3.0f, y, 0.0f}), points.push_back({3.0f, y, 0.0f});  // +-pi, +-0
    points.push_back({0.0f, 0.0f, 0.0f});
    const std::vector<int> column = columnsOf(points, step, phase, columns);
    for (std::size_t i = 0; i < points.size(); ++i, ++cases)
      wrong += column[i] != libraryColumn(points[i][0], points[i][1], step, phase, columns);
    const float inv_step = static_cast<float>(1.0 / step), phase_f = static_cast<float>(phase);
    for (std::size_t i = 0; i + 4 <= points.size(); i += 4) {
      Lanes x, y, z;
      gppc::detail::loadPoints(points[i].data(), x, y, z);
      at_edge += __builtin_popcount(
          static_cast<unsigned>(gppc::detail::azimuthLanes(x, y, inv_step, phase_f, columns).edge_bits));
    }
  }
  EXPECT_EQ(wrong, 0) << "of " << cases;
  EXPECT_GT(at_edge, 100000);
}

// Four returns a pass: each gets its own bin and column whatever the others in its lanes are
// (NaN ones, the origin, returns on edges), the returns skipped are exactly those not finite,
// and a count that is no multiple of four loses none at the end.
TEST(ScanAngles, LanesGiveEachReturnsBinAndColumn) {
  std::mt19937 rng(4242);
  std::uniform_real_distribution<float> coordinate(-60.0f, 60.0f);
  const double step = 2.0 * M_PI / 2048 * (1.0 + 3e-5), phase = 0.3;
  const int columns = static_cast<int>(std::lround(2.0 * M_PI / step));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Point> points;
  for (int i = 0; i < 200003; ++i) {
    Point p = i % 2 ? onBinEdge(rng) : Point{coordinate(rng), coordinate(rng), coordinate(rng)};
    if (i % 7 == 0) p = {nan, nan, nan};
    if (i % 13 == 0) p = {1.0f, nan, 2.0f};
    if (i % 11 == 0) p = {0.0f, 0.0f, i % 2 ? 1.0f : 0.0f};  // straight up, or the origin
    points.push_back(p);
  }
  const std::vector<int> bin = binsOf(points), column = columnsOf(points, step, phase, columns);
  int wrong = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& [x, y, z] = points[i];
    wrong += bin[i] != (finite(points[i]) ? libraryBin(x, y, z) : -1);
    wrong += column[i] != (finite(points[i]) ? libraryColumn(x, y, step, phase, columns) : -1);
  }
  EXPECT_EQ(wrong, 0) << "of " << points.size() << " returns";
  EXPECT_NE(bin.back(), -1);  // the last, alone in its block
}
