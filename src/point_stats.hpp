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
  // adding q q^T: the ground stage refits planes on 10,000-20,000 points several times per frame).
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

/// Mean and scatter of 3D points gathered one at a time, in one pass: sums of the points and of
/// their products taken about a fixed origin near them (in double, the cancellation of the
/// one-pass formula costs about 1e-9 of a floor's thickness variance, from points within tens of
/// metres of the origin). The ground stage's refits gather their inliers into it as it tests
/// them, instead of copying them out for meanAndScatter's two passes.
class Moments3 {
 public:
  explicit Moments3(const Eigen::Vector3d& origin) : origin_(origin) {}
  void add(const Eigen::Vector3f& p) {
    const Eigen::Vector3d q = p.cast<double>() - origin_;
    ++n_;
    sx_ += q.x(), sy_ += q.y(), sz_ += q.z();
    xx_ += q.x() * q.x(), xy_ += q.x() * q.y(), xz_ += q.x() * q.z();
    yy_ += q.y() * q.y(), yz_ += q.y() * q.z(), zz_ += q.z() * q.z();
  }
  [[nodiscard]] std::size_t count() const { return n_; }
  /// The points' mean and scatter matrix (sum of outer products about the mean); n > 0.
  [[nodiscard]] std::pair<Eigen::Vector3d, Eigen::Matrix3d> meanAndScatter() const {
    const double n = static_cast<double>(n_);
    const Eigen::Vector3d s(sx_, sy_, sz_);
    const Eigen::Vector3d m = s / n;
    Eigen::Matrix3d scatter;
    scatter << xx_, xy_, xz_, xy_, yy_, yz_, xz_, yz_, zz_;
    scatter -= n * m * m.transpose();
    return {origin_ + m, scatter};
  }

 private:
  Eigen::Vector3d origin_;
  std::size_t n_ = 0;
  double sx_ = 0, sy_ = 0, sz_ = 0, xx_ = 0, xy_ = 0, xz_ = 0, yy_ = 0, yz_ = 0, zz_ = 0;
};

}  // namespace gppc::detail
