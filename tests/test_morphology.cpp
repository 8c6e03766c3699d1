// The matcher's box dilation (words of 8 cells, windows by doubling) against the definition:
// each output cell is 1 exactly when an input cell within r cells (a square) is 1.
#include <gtest/gtest.h>

#include <random>

#include "morphology.hpp"

namespace {

std::vector<std::uint8_t> bruteForceDilation(const std::vector<std::uint8_t>& in, int cols, int rows, int r) {
  std::vector<std::uint8_t> out(in.size(), 0);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      for (int dy = -r; dy <= r && !out[static_cast<std::size_t>(y) * cols + x]; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const int u = x + dx, v = y + dy;
          if (u >= 0 && v >= 0 && u < cols && v < rows && in[static_cast<std::size_t>(v) * cols + u]) {
            out[static_cast<std::size_t>(y) * cols + x] = 1;
            break;
          }
        }
  return out;
}

}  // namespace

TEST(Morphology, DilationIsTheBoxMaximum) {
  // Widths that are and are not multiples of the 8-cell words, radii from 0 to beyond the
  // image, densities from a few cells to most; the same output buffer reused throughout.
  std::mt19937 rng(20261220);
  std::vector<std::uint8_t> out;
  int cases = 0, wrong = 0;
  for (int k = 0; k < 300; ++k) {
    const int cols = 1 + static_cast<int>(rng() % 70), rows = 1 + static_cast<int>(rng() % 50);
    const int r = static_cast<int>(rng() % 24);
    const unsigned per_mille = rng() % 300;
    std::vector<std::uint8_t> in(static_cast<std::size_t>(cols) * rows);
    for (auto& v : in) v = rng() % 1000 < per_mille;
    gppc::detail::dilateBox(in, cols, rows, r, out);
    ++cases;
    if (out != bruteForceDilation(in, cols, rows, r)) {
      ++wrong;
      ADD_FAILURE() << cols << " x " << rows << ", r " << r << ", " << per_mille << " per mille set";
    }
  }
  EXPECT_EQ(wrong, 0) << "of " << cases;
}

TEST(Morphology, ASingleCellBecomesItsSquareClippedByTheEdges) {
  std::vector<std::uint8_t> in(10 * 6, 0), out;
  in[1 * 10 + 8] = 1;  // (8, 1)
  gppc::detail::dilateBox(in, 10, 6, 2, out);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 10; ++x)
      EXPECT_EQ(out[static_cast<std::size_t>(y) * 10 + x], (x >= 6 && y <= 3) ? 1 : 0) << x << ", " << y;
}
