#include "morphology.hpp"

#include <cstring>

namespace gppc::detail {

namespace {

inline void store8(std::uint8_t* p, std::uint64_t v) { std::memcpy(p, &v, 8); }
/// dst[i] = a[i] | b[i] for n bytes, 8 at a time (n rounded up: the buffers have 8 spare bytes).
inline void orBytes(std::uint8_t* dst, const std::uint8_t* a, const std::uint8_t* b, std::size_t n) {
  for (std::size_t i = 0; i < n; i += 8) store8(dst + i, load8(a + i) | load8(b + i));
}

}  // namespace

void dilateBox(const std::vector<std::uint8_t>& in, int cols, int rows, int r, std::vector<std::uint8_t>& out) {
  // This thread's buffers, kept between calls (a LiDAR's grid has a million cells).
  thread_local std::vector<std::uint8_t> line_buffer, column_buffer;
  const int w = 2 * r + 1;
  int p = 1;
  while (2 * p <= w) p *= 2;
  const std::size_t n = static_cast<std::size_t>(cols);
  const std::size_t padded = n + 2 * static_cast<std::size_t>(r + p) + 8;
  std::vector<std::uint8_t>& line = line_buffer;
  line.assign(padded + static_cast<std::size_t>(p) + 8, 0);
  const std::size_t padded_rows = static_cast<std::size_t>(rows) + 2 * (r + p);
  std::vector<std::uint8_t>& col = column_buffer;
  col.assign(padded_rows * n + 16, 0);
  // Along the rows: each row copied after r zero cells, with zeros after it (r + p and more), its
  // dilation written into the column buffer, which has r zero rows above and over r + p below.
  for (int y = 0; y < rows; ++y) {
    const std::uint8_t* src = in.data() + static_cast<std::size_t>(y) * n;
    std::uint8_t* l = line.data();
    std::memset(l, 0, padded);
    std::memcpy(l + r, src, n);
    // l[j] = OR of the q cells from j on, q doubling up to p; cell x's window [x - r, x + r] is
    // then l[x..x+2r], the OR of l[x] and l[x + w - p].
    for (int q = 1; q < p; q *= 2)
      for (std::size_t j = 0; j + q < padded; j += 8) store8(l + j, load8(l + j) | load8(l + j + q));
    std::uint8_t* dst = col.data() + (static_cast<std::size_t>(y) + r) * n;
    const std::uint8_t* second = l + (w - p);
    orBytes(dst, l, second, n);
  }
  // Each row's 8-byte tail spilled into the next, which was written after it; the last one's
  // spill is cleared here.
  std::memset(col.data() + (static_cast<std::size_t>(rows) + r) * n, 0, (padded_rows - rows - r) * n + 16);
  // Along the columns, the same way, whole rows at a time.
  const std::size_t total = padded_rows * n;
  for (int q = 1; q < p; q *= 2) {
    const std::size_t shift = static_cast<std::size_t>(q) * n;
    std::uint8_t* c = col.data();
    for (std::size_t i = 0; i + shift < total; i += 8) store8(c + i, load8(c + i) | load8(c + i + shift));
  }
  out.resize(in.size() + 8);
  orBytes(out.data(), col.data(), col.data() + static_cast<std::size_t>(w - p) * n, in.size());
  out.resize(in.size());
}

}  // namespace gppc::detail
