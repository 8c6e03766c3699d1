// The scan's elevation bins and azimuth columns by polynomial arc tangent (src/scan_angles.hpp)
// against the library formulas they replace: the same bin and column for every return, those
// on a bin's edge included.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "scan_angles.hpp"

namespace {

using gppc::detail::approxAtan2;
using gppc::detail::azimuthColumn;
using gppc::detail::elevationBin;
using gppc::detail::nearEdge;
using gppc::detail::roundHalfAway;

constexpr float kBinDeg = 0.02f;  // scan_surface.cpp's bin
constexpr int kBins = 9001;

int libraryBin(float x, float y, float z) {
  const double el = std::atan2(z, std::hypot(x, y)) * 180.0 / M_PI;
  return std::clamp(static_cast<int>(std::lround((el + 90.0) / kBinDeg)), 0, kBins - 1);
}

int libraryColumn(float x, float y, double step, double phase, int columns) {
  const double a = std::atan2(y, x);
  return static_cast<int>(((std::lround(a / step - phase) % columns) + columns) % columns);
}

}  // namespace

TEST(ScanAngles, RoundingIsLround) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> wide(-1e6, 1e6);
  for (double x : {0.0, -0.0, 0.5, -0.5, 1.5, -1.5, 2.5, 0.49999999999999994, -0.49999999999999994,
                   4503599627370495.5, 1e-300, -2.5000000000000004})
    EXPECT_EQ(roundHalfAway(x), std::lround(x)) << x;
  for (int i = 0; i < 100000; ++i) {
    const double x = wide(rng) * (i % 2 ? 1.0 : 1e-3);
    ASSERT_EQ(roundHalfAway(x), std::lround(x)) << x;
  }
}

TEST(ScanAngles, ArcTangentIsWithin4e8Rad) {
  double worst = 0.0;
  for (int i = 0; i <= 200000; ++i) {
    const double a = -M_PI + 2.0 * M_PI * i / 200000.0;
    for (const double r : {1e-3, 1.0, 80.0}) {
      const double x = r * std::cos(a), y = r * std::sin(a);
      worst = std::max(worst, std::abs(approxAtan2(y, x) - std::atan2(y, x)));
      // The pair version (organizeScan's) gives each lane the scalar value to the bit.
      const gppc::detail::Double2 pair = approxAtan2(gppc::detail::Double2{y, -x}, gppc::detail::Double2{x, y});
      ASSERT_EQ(pair[0], approxAtan2(y, x)) << x << " " << y;
      ASSERT_EQ(pair[1], approxAtan2(-x, y)) << x << " " << y;
    }
  }
  EXPECT_LT(worst, 4e-8);
  EXPECT_GT(worst, 1e-9);  // an approximation, so that the exact fallback is needed at edges
  // Axes (exact) and diagonals, signed zeros as atan2.
  for (const double x : {1.0, -1.0, 0.0, -0.0})
    for (const double y : {1.0, -1.0, 0.0, -0.0}) {
      if (x == 0.0 && y == 0.0) continue;
      EXPECT_NEAR(approxAtan2(y, x), std::atan2(y, x), x * y == 0.0 ? 1e-15 : 4e-8) << x << " " << y;
      EXPECT_EQ(std::signbit(approxAtan2(y, x)), std::signbit(std::atan2(y, x))) << x << " " << y;
    }
}

TEST(ScanAngles, ElevationBinsAreTheLibraryFormulas) {
  std::mt19937 rng(20261220);
  std::uniform_real_distribution<float> coordinate(-60.0f, 60.0f), unit(0.0f, 1.0f);
  int wrong = 0, at_edge = 0;
  const auto check = [&](float x, float y, float z) {
    const double r = std::sqrt(double(x) * x + double(y) * y);
    at_edge += (r > 0.0 || z != 0.0) && nearEdge((approxAtan2(z, r) * (180.0 / M_PI) + 90.0) / kBinDeg);
    wrong += elevationBin(x, y, z, kBinDeg, kBins) != libraryBin(x, y, z);
  };
  for (int i = 0; i < 300000; ++i) check(coordinate(rng), coordinate(rng), coordinate(rng));
  // Returns of beams whose elevation is a bin's edge, within float rounding of it (a uniform
  // 128-beam model's every other beam lies so), at any azimuth and range.
  for (int i = 0; i < 300000; ++i) {
    const int k = static_cast<int>(unit(rng) * 9000.0f);
    const double el = ((k + 0.5) * static_cast<double>(kBinDeg) - 90.0) * M_PI / 180.0;
    const double az = 2.0 * M_PI * unit(rng), range = 0.5 + 80.0 * unit(rng);
    check(static_cast<float>(range * std::cos(el) * std::cos(az)), static_cast<float>(range * std::cos(el) * std::sin(az)),
          static_cast<float>(range * std::sin(el)));
  }
  for (const float z : {0.0f, 1.0f, -1.0f}) check(0.0f, 0.0f, z);  // straight up, down, the origin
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
    const auto check = [&](float x, float y) {
      ++cases;
      at_edge += (x != 0.0f || y != 0.0f) && nearEdge(approxAtan2(y, x) / step - phase);
      wrong += azimuthColumn(x, y, step, phase, columns) != libraryColumn(x, y, step, phase, columns);
    };
    for (int i = 0; i < 100000; ++i) check(coordinate(rng), coordinate(rng));
    for (int i = 0; i < 50000; ++i) {  // on the columns' edges, within float rounding
      const double a = (std::floor(unit(rng) * columns) - columns / 2 + 0.5 + phase) * step;
      const double range = 0.5 + 80.0 * unit(rng);
      check(static_cast<float>(range * std::cos(a)), static_cast<float>(range * std::sin(a)));
    }
    for (const float y : {0.0f, -0.0f}) check(-3.0f, y), check(3.0f, y);  // +-pi, +-0
    check(0.0f, 0.0f);
  }
  EXPECT_EQ(wrong, 0) << "of " << cases;
  EXPECT_GT(at_edge, 100000);
}

// organizeScan() takes the arc tangents of two returns at a time (one SIMD pair): each lane
// must give the single return's bin and column, whatever its neighbour, a NaN one included.
TEST(ScanAngles, PairsGiveEachReturnsBinAndColumn) {
  std::mt19937 rng(4242);
  std::uniform_real_distribution<float> coordinate(-60.0f, 60.0f), unit(0.0f, 1.0f);
  const double step = 2.0 * M_PI / 2048 * (1.0 + 3e-5), phase = 0.3;
  const int columns = static_cast<int>(std::lround(2.0 * M_PI / step));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto onEdge = [&] {  // a return whose elevation lies within float rounding of a bin's edge
    const int k = static_cast<int>(unit(rng) * 9000.0f);
    const double el = ((k + 0.5) * static_cast<double>(kBinDeg) - 90.0) * M_PI / 180.0;
    const double az = (std::floor(unit(rng) * columns) + 0.5 + phase) * step, range = 0.5 + 80.0 * unit(rng);
    return std::array<float, 3>{static_cast<float>(range * std::cos(el) * std::cos(az)),
                                static_cast<float>(range * std::cos(el) * std::sin(az)),
                                static_cast<float>(range * std::sin(el))};
  };
  int wrong = 0, pairs = 0;
  for (int i = 0; i < 200000; ++i) {
    std::array<float, 3> p = i % 2 ? onEdge() : std::array<float, 3>{coordinate(rng), coordinate(rng), coordinate(rng)};
    std::array<float, 3> q = i % 3 ? onEdge() : std::array<float, 3>{coordinate(rng), coordinate(rng), coordinate(rng)};
    if (i % 7 == 0) q = {nan, nan, nan};
    if (i % 11 == 0) p = {0.0f, 0.0f, i % 2 ? 1.0f : 0.0f};  // straight up, or the origin
    const bool q_valid = i % 7 != 0;
    const auto bins = gppc::detail::elevationBins(p.data(), q.data(), {true, q_valid}, kBinDeg, kBins);
    const auto cols = gppc::detail::azimuthColumns(p.data(), q.data(), {true, q_valid}, step, phase, columns);
    ++pairs;
    wrong += bins[0] != elevationBin(p[0], p[1], p[2], kBinDeg, kBins);
    wrong += cols[0] != azimuthColumn(p[0], p[1], step, phase, columns);
    wrong += bins[1] != (q_valid ? elevationBin(q[0], q[1], q[2], kBinDeg, kBins) : -1);
    wrong += cols[1] != (q_valid ? azimuthColumn(q[0], q[1], step, phase, columns) : -1);
  }
  EXPECT_EQ(wrong, 0) << "of " << pairs << " pairs";
}
