#include "draw.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include <fmt/format.h>

namespace gppc::io {

cv::Mat drawGridMap(const DetectionResult& r, int scale) {
  const GridMap& g = r.grid;
  if (g.cols == 0 || g.rows == 0) {
    cv::Mat empty(120, 320, CV_8UC3, cv::Scalar(0, 0, 0));
    cv::putText(empty, r.ground.found ? "empty grid" : "no ground", {10, 60},
                cv::FONT_HERSHEY_SIMPLEX, 0.7, {0, 0, 255}, 2);
    return empty;
  }
  cv::Mat img(g.rows, g.cols, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int row = 0; row < g.rows; ++row)
    for (int col = 0; col < g.cols; ++col) {
      const std::size_t i = g.index(col, row);
      // Image rows grow downward: flip so that +v (forward for a camera) is up.
      auto& px = img.at<cv::Vec3b>(g.rows - 1 - row, col);
      if (g.occupied[i]) {
        const int shade = 110 + static_cast<int>(145.0f * std::min(1.0f, g.max_height[i] / 0.4f));
        px = cv::Vec3b(static_cast<uchar>(shade), static_cast<uchar>(shade), static_cast<uchar>(shade));
      } else if (g.free[i]) {
        px = cv::Vec3b(50, 40, 40);
      }
    }
  cv::resize(img, img, {}, scale, scale, cv::INTER_NEAREST);
  const auto toPixel = [&](const Eigen::Vector2f& uv) {
    const Eigen::Vector2f c = g.toCell(uv);
    return cv::Point2f((c.x() + 0.5f) * scale, (g.rows - 0.5f - c.y()) * scale);
  };
  for (const BodyMatch& m : r.matches) {
    const Eigen::Vector2f axis(std::cos(m.heading), std::sin(m.heading));
    const Eigen::Vector2f across(-axis.y(), axis.x());
    std::vector<cv::Point> box;
    for (const auto& [a, b] : {std::pair{1, 1}, {1, -1}, {-1, -1}, {-1, 1}})
      box.push_back(toPixel(m.center + 0.5f * m.length * a * axis + 0.5f * m.width * b * across));
    cv::polylines(img, box, true, {0, 220, 0}, 2, cv::LINE_AA);
    cv::line(img, toPixel(m.feet), toPixel(m.head), {0, 160, 255}, 1, cv::LINE_AA);
    cv::circle(img, toPixel(m.head), 3 * scale, {0, 0, 255}, cv::FILLED, cv::LINE_AA);
    cv::putText(img, fmt::format("{:.2f}", m.score), toPixel(m.center) + cv::Point2f(6, -6),
                cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 255, 255}, 1, cv::LINE_AA);
  }
  return img;
}

cv::Mat drawDepth(const CloudView& cloud) {
  cv::Mat depth(cloud.height, cloud.width, CV_8UC1, cv::Scalar(0));
  cv::Mat valid(cloud.height, cloud.width, CV_8UC1, cv::Scalar(0));
  float lo = 1e9f, hi = 0.0f;
  for (const auto& p : cloud.points)
    if (isFinite(p)) lo = std::min(lo, p.norm()), hi = std::max(hi, p.norm());
  for (int v = 0; v < cloud.height; ++v)
    for (int u = 0; u < cloud.width; ++u) {
      const Point3f& p = cloud.points[static_cast<std::size_t>(v) * cloud.width + u];
      if (!isFinite(p)) continue;
      depth.at<uchar>(v, u) = static_cast<uchar>(255.0f * (hi - p.norm()) / std::max(1e-3f, hi - lo));
      valid.at<uchar>(v, u) = 255;
    }
  cv::Mat colour;
  cv::applyColorMap(depth, colour, cv::COLORMAP_JET);
  cv::Mat out(colour.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  colour.copyTo(out, valid);
  return out;
}

cv::Mat sideBySide(const cv::Mat& left, const cv::Mat& right) {
  cv::Mat scaled;
  const double s = static_cast<double>(left.rows) / right.rows;
  cv::resize(right, scaled, {}, s, s, cv::INTER_NEAREST);
  cv::Mat out;
  cv::hconcat(left, scaled, out);
  return out;
}

void writePng(const std::string& path, const cv::Mat& image) {
  if (!cv::imwrite(path, image)) throw std::runtime_error(fmt::format("{}: cannot write PNG", path));
}

cv::Mat contactSheet(const std::vector<cv::Mat>& tiles, const std::vector<std::string>& captions,
                     int tile) {
  const int per_row = 4, caption_h = 22;
  const int n = static_cast<int>(tiles.size());
  const int rows = std::max(1, (n + per_row - 1) / per_row);
  cv::Mat sheet(rows * (tile + caption_h), per_row * tile, CV_8UC3, cv::Scalar(30, 30, 30));
  for (int i = 0; i < n; ++i) {
    const cv::Mat& t = tiles[i];
    const double s = std::min(double(tile) / t.cols, double(tile) / t.rows);
    cv::Mat small;
    cv::resize(t, small, {}, s, s, cv::INTER_AREA);
    const int x = (i % per_row) * tile, y = (i / per_row) * (tile + caption_h);
    small.copyTo(sheet(cv::Rect(x, y, small.cols, small.rows)));
    if (i < static_cast<int>(captions.size()))
      cv::putText(sheet, captions[i], {x + 4, y + tile + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.42,
                  {255, 255, 255}, 1, cv::LINE_AA);
  }
  return sheet;
}

}  // namespace gppc::io
