// Benchmarks: gppc stage by stage and whole, and the same method assembled the usual way from
// PCL and OpenCV (the reference), on the same clouds, timed the same way (from a cloud in
// memory to detections; file loading is not timed). Run: bench/run.sh (see README).
#include <benchmark/benchmark.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/filters/filter.h>
#include <pcl/filters/project_inliers.h>
#include <pcl/point_types.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <map>
#include <opencv2/imgproc.hpp>

#include "gppc/detector.hpp"
#include "gppc/scan_surface.hpp"
#include "inputs.hpp"
#include "rasterize_above_ground.hpp"

using namespace gppc;
using bench::configFor;
using bench::Input;
using bench::inputs;
using bench::lidarPreset;

namespace {

void reportMemory(benchmark::State& state) {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["peak_rss_MiB"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
}

void BM_gppc(benchmark::State& state, const std::string& name) {
  const Input& in = inputs().at(name);
  const Detector detector(configFor(in));
  std::size_t found = 0;
  // Also the least frame time: on a shared machine the median drifts with the other tenants'
  // load (up to 50 % between runs of one binary), the least frame much less.
  double least_ms = std::numeric_limits<double>::infinity();
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const auto r = detector.detect(in.view());
    least_ms = std::min(least_ms, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    found = r.casualties.size();
    benchmark::DoNotOptimize(found);
  }
  state.counters["least_ms"] = least_ms;
  state.counters["points"] = static_cast<double>(in.points.size());
  state.counters["casualties"] = static_cast<double>(found);
  reportMemory(state);
}

void BM_gppc_stage(benchmark::State& state, const std::string& name, int stage) {
  const Input& in = inputs().at(name);
  const DetectorConfig config = configFor(in);
  const Detector detector(config);
  const auto ground = estimateGroundPlane(in.view(), config.ground);
  // As Detector::detect has them: "project" is the projection and the grid map in one stage,
  // "grid" the scan's surface filled into that grid where the config asks (else nothing).
  const auto rasterize = [&] {
    return detail::rasterizeAboveGround(in.view(), ground.plane, config.ground, config.projection,
                                        config.grid).grid;
  };
  const auto fill = [&](GridMap g) {
    if (config.scan.fill_surface)
      g = fillScanSurface(std::move(g), in.view(), organizeScan(in.view()), ground.plane,
                          config.ground, config.projection, config.scan, config.grid.max_range);
    return g;
  };
  const GridMap raster = rasterize();
  const GridMap grid = fill(raster);
  for (auto _ : state) {
    if (stage == 0) benchmark::DoNotOptimize(estimateGroundPlane(in.view(), config.ground));
    if (stage == 1) benchmark::DoNotOptimize(rasterize());
    if (stage == 2) {
      state.PauseTiming();  // the copy of the grid the fill takes is not the fill's
      GridMap g = raster;
      state.ResumeTiming();
      benchmark::DoNotOptimize(fill(std::move(g)));
    }
    if (stage == 3) benchmark::DoNotOptimize(detector.matcher().match(grid));
  }
}

/// Building a detector: the template bank read and every template rotated at both levels (the
/// default bank: 42 templates x 72 rotations x 2 levels), what a command-line run or a node
/// pays once before its first frame.
void BM_construct(benchmark::State& state, bool lidar) {
  const DetectorConfig config = lidar ? lidarPreset() : DetectorConfig{};
  std::size_t templates = 0;
  for (auto _ : state) {
    const Detector detector(config);
    templates = detector.matcher().bank().templates.size();
    benchmark::DoNotOptimize(templates);
  }
  state.counters["templates"] = static_cast<double>(templates);
}

/// The method the usual way: PCL RANSAC (perpendicular-plane model, 0.02 m, tilt bound),
/// ExtractIndices, ProjectInliers, an OpenCV occupancy image, cv::matchTemplate of one
/// template rotated in 10 degree steps (TM_CCOEFF_NORMED).
void BM_reference(benchmark::State& state, const std::string& name) {
  const Input& in = inputs().at(name);
  const DetectorConfig config = configFor(in);
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : in.points) cloud->push_back({p.x(), p.y(), p.z()});
  // The straight supine template of gppc's bank, as an 8-bit image, and its rotations.
  const TemplateBank bank = makeDefaultTemplateBank(0.02f);
  const BodyTemplate& t = bank.templates.front();
  cv::Mat tmpl(t.rows, t.cols, CV_8UC1);
  for (int r = 0; r < t.rows; ++r)
    for (int c = 0; c < t.cols; ++c) tmpl.at<uchar>(r, c) = t.height[r * t.cols + c] > 0 ? 255 : 0;
  const int side = static_cast<int>(std::hypot(t.rows, t.cols)) + 2;
  std::vector<cv::Mat> rotated;
  for (int a = 0; a < 360; a += 10) {
    cv::Mat canvas = cv::Mat::zeros(side, side, CV_8UC1);
    for (int r = 0; r < t.rows; ++r)
      for (int c = 0; c < t.cols; ++c)
        canvas.at<uchar>((side - t.rows) / 2 + r, (side - t.cols) / 2 + c) = tmpl.at<uchar>(r, c);
    cv::Mat out;
    cv::warpAffine(canvas, out, cv::getRotationMatrix2D({side / 2.0f, side / 2.0f}, a, 1.0),
                   canvas.size(), cv::INTER_NEAREST);
    rotated.push_back(out);
  }
  double best_score = 0;
  for (auto _ : state) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr valid(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::Indices kept;
    cloud->is_dense = false;
    pcl::removeNaNFromPointCloud(*cloud, *valid, kept);
    pcl::SACSegmentation<pcl::PointXYZ> seg;
    seg.setOptimizeCoefficients(true);
    seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setDistanceThreshold(0.02);
    seg.setMaxIterations(1000);
    seg.setAxis(Eigen::Vector3f(in.up[0], in.up[1], in.up[2]));
    seg.setEpsAngle(config.ground.max_tilt_deg * M_PI / 180.0);
    seg.setInputCloud(valid);
    pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
    pcl::ModelCoefficients::Ptr coefficients(new pcl::ModelCoefficients);
    seg.segment(*inliers, *coefficients);
    if (inliers->indices.empty()) continue;
    pcl::ExtractIndices<pcl::PointXYZ> extract;
    pcl::PointCloud<pcl::PointXYZ>::Ptr rest(new pcl::PointCloud<pcl::PointXYZ>);
    extract.setInputCloud(valid);
    extract.setIndices(inliers);
    extract.setNegative(true);
    extract.filter(*rest);
    // Keep the same height band as gppc before projecting.
    Plane plane{Eigen::Vector3f(coefficients->values[0], coefficients->values[1], coefficients->values[2]),
                coefficients->values[3]};
    if (plane.offset < 0) plane.normal = -plane.normal, plane.offset = -plane.offset;
    pcl::PointCloud<pcl::PointXYZ>::Ptr band(new pcl::PointCloud<pcl::PointXYZ>);
    for (const auto& p : *rest) {
      const float h = plane.signedDistance({p.x, p.y, p.z});
      if (h > 0.03f && h < 0.6f) band->push_back(p);
    }
    pcl::ProjectInliers<pcl::PointXYZ> project;
    project.setModelType(pcl::SACMODEL_PLANE);
    project.setInputCloud(band);
    project.setModelCoefficients(coefficients);
    pcl::PointCloud<pcl::PointXYZ> projected;
    project.filter(projected);
    const GroundFrame frame = GroundFrame::fromPlane(plane);
    float lo_u = 1e9f, lo_v = 1e9f, hi_u = -1e9f, hi_v = -1e9f;
    std::vector<Eigen::Vector2f> uv;
    for (const auto& p : projected) {
      const Eigen::Vector2f q = frame.toPlane({p.x, p.y, p.z});
      if (!std::isfinite(q.x()) || !std::isfinite(q.y()) || q.norm() > config.grid.max_range) continue;
      uv.push_back(q);
      lo_u = std::min(lo_u, q.x()), hi_u = std::max(hi_u, q.x());
      lo_v = std::min(lo_v, q.y()), hi_v = std::max(hi_v, q.y());
    }
    if (uv.empty()) continue;
    const int cols = static_cast<int>((hi_u - lo_u) / 0.02f) + 1, rows = static_cast<int>((hi_v - lo_v) / 0.02f) + 1;
    cv::Mat image = cv::Mat::zeros(std::max(rows, side), std::max(cols, side), CV_8UC1);
    for (const auto& q : uv) {
      const int r = static_cast<int>((q.y() - lo_v) / 0.02f), c = static_cast<int>((q.x() - lo_u) / 0.02f);
      if (r >= 0 && c >= 0 && r < image.rows && c < image.cols) image.at<uchar>(r, c) = 255;
    }
    best_score = 0;
    for (const cv::Mat& r : rotated) {
      cv::Mat scores;
      cv::matchTemplate(image, r, scores, cv::TM_CCOEFF_NORMED);
      double max_value = 0;
      cv::minMaxLoc(scores, nullptr, &max_value);
      best_score = std::max(best_score, max_value);
    }
    benchmark::DoNotOptimize(best_score);
  }
  state.counters["points"] = static_cast<double>(in.points.size());
  state.counters["best_score"] = best_score;
  reportMemory(state);
}

const int registered = [] {
  benchmark::RegisterBenchmark("construct/camera", BM_construct, false)->Unit(benchmark::kMillisecond)->Iterations(3);
  benchmark::RegisterBenchmark("construct/lidar", BM_construct, true)->Unit(benchmark::kMillisecond)->Iterations(3);
  const char* stages[] = {"ground", "project", "grid", "match"};
  for (const auto& [name, in] : inputs()) {
    const bool scale = name.rfind("scale_", 0) == 0 || name.rfind("grid_", 0) == 0;
    benchmark::RegisterBenchmark(("gppc/" + name).c_str(), BM_gppc, name)
        ->Unit(benchmark::kMillisecond)
        ->MinTime(1.0)
        ->ComputeStatistics("min", [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); });
    if (scale) continue;
    for (int s = 0; s < 4; ++s)
      benchmark::RegisterBenchmark(("gppc_" + std::string(stages[s]) + "/" + name).c_str(), BM_gppc_stage, name, s)
          ->Unit(benchmark::kMillisecond)->MinTime(0.5);
    if (name.rfind("lidar_", 0) != 0)
      benchmark::RegisterBenchmark(("reference/" + name).c_str(), BM_reference, name)
          ->Unit(benchmark::kMillisecond)->MinTime(1.0);
  }
  return 0;
}();

}  // namespace

BENCHMARK_MAIN();
