// Pictures a person can check: the grid map with detections, and contact sheets.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "gppc/detector.hpp"

namespace gppc::io {

/// The grid map seen from above (forward up): occupied cells shaded by height, seen-free
/// floor dark grey, unknown black; each detection a rotated rectangle (length x width along
/// its axis) with a filled disc on the head end and its score.
[[nodiscard]] cv::Mat drawGridMap(const DetectionResult& result, int scale = 2);
/// An organized cloud as the camera saw it: depth in false colour (near red, far blue), no
/// return black.
[[nodiscard]] cv::Mat drawDepth(const CloudView& cloud);
/// Two pictures side by side, the second scaled to the first's height.
[[nodiscard]] cv::Mat sideBySide(const cv::Mat& left, const cv::Mat& right);
void writePng(const std::string& path, const cv::Mat& image);
/// Tiles images of any size into one sheet with a caption under each.
[[nodiscard]] cv::Mat contactSheet(const std::vector<cv::Mat>& tiles,
                                   const std::vector<std::string>& captions, int tile = 320);

}  // namespace gppc::io
