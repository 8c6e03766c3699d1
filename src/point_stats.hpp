// Mean and scatter matrix of a set of fixed-size Eigen points, accumulated in double: the
// plane fits and the region shapes share it.
#pragma once

#include <array>

#include <Eigen/Core>
#include <utility>

namespace gppc::detail {

/// Mean of the points and their scatter matrix (sum of outer products about the mean).
template <typename Range>
auto meanAndScatter(const Range& points) {
  using Point = std::decay_t<decltype(*std::begin(points))>;
  constexpr int D = Point::RowsAtCompileTime;
  using Vec = Eigen::Matrix<double, D, 1>;
  using Mat = Eigen::Matrix<double, D, D>;
  Vec mean = Vec::Zero();
  std::size_t n = 0;
  for (const auto& p : points) mean += p.template cast<double>(), ++n;
  mean /= static_cast<double>(n);
  // The upper triangle only, one running sum per entry (the same sums, in the same order, as
  // adding q q^T: the ground stage refits planes on 20,000 points several times per frame).
  std::array<double, D*(D + 1) / 2> sums{};
  for (const auto& p : points) {
    const Vec q = p.template cast<double>() - mean;
    int k = 0;
    for (int i = 0; i < D; ++i)
      for (int j = i; j < D; ++j) sums[k++] += q(i) * q(j);
  }
  Mat scatter;
  int k = 0;
  for (int i = 0; i < D; ++i)
    for (int j = i; j < D; ++j) scatter(i, j) = scatter(j, i) = sums[k++];
  return std::pair<Vec, Mat>{mean, scatter};
}

}  // namespace gppc::detail
