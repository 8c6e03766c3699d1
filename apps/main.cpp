// gppc: casualty detection from 3D point clouds.
//   gppc detect   clouds -> one JSON line each (the CLI contract in README.md)
//   gppc sim      rendered scenes with ground truth
//   gppc eval     scores detections against ground truth
//   gppc templates  writes the template bank
//   gppc config   prints the default config as YAML
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <unistd.h>

#include <fmt/format.h>

#include "cloud_io.hpp"
#include "config_yaml.hpp"
#include "draw.hpp"
#include "gppc/detector.hpp"
#include "gppc/eval/evaluate.hpp"
#include "gppc/sim/generate.hpp"
#include "json_io.hpp"

namespace fs = std::filesystem;
using namespace gppc;

namespace {

void progress(std::size_t done, std::size_t total) {
  if (!isatty(STDERR_FILENO) || total < 20) return;
  const int width = 40;
  const int filled = static_cast<int>(width * done / total);
  std::fprintf(stderr, "\r[%s%s] %zu/%zu", std::string(filled, '#').c_str(),
               std::string(width - filled, '.').c_str(), done, total);
  if (done == total) std::fprintf(stderr, "\n");
}

int runDetect(const std::vector<std::string>& inputs, const std::string& config_path,
              const std::string& png_dir, const std::string& intrinsics_text) {
  const DetectorConfig config = io::configFrom(config_path);
  std::optional<io::Intrinsics> intrinsics;
  if (!intrinsics_text.empty()) intrinsics = io::parseIntrinsics(intrinsics_text);
  if (!png_dir.empty()) fs::create_directories(png_dir);
  const Detector detector(config);
  int status = 0;
  for (const std::string& input : inputs) {
    try {
      const io::LoadedCloud cloud = io::loadCloud(input, intrinsics);
      const DetectionResult result = detector.detect(cloud.view());
      std::cout << io::detectionJson(input, result).dump() << std::endl;
      if (result.scan_rings == 0)
        std::cerr << "gppc: " << input << ": warning: scan.fill_surface is on but the cloud has no "
                  << "LiDAR rings (is it a LiDAR scan, in the LiDAR's frame with z its spin axis?); "
                     "nothing was filled\n";
      if (!png_dir.empty()) {
        // An organized cloud also shows what the camera saw, beside the grid map.
        const cv::Mat grid = io::drawGridMap(result);
        const CloudView view = cloud.view();
        io::writePng((fs::path(png_dir) / (fs::path(input).stem().string() + ".png")).string(),
                     view.organized() ? io::sideBySide(io::drawDepth(view), grid) : grid);
      }
    } catch (const std::exception& e) {
      std::cerr << "gppc: " << input << ": " << e.what() << "\n";
      status = 1;
    }
  }
  return status;
}

int runSim(const std::string& protocol, int count, std::uint64_t seed, const std::string& out,
           const std::string& mesh_path) {
  sim::Assets assets;
  if (protocol == "makehuman" || protocol == "makehuman_lidar") {
    if (mesh_path.empty())
      throw std::runtime_error(fmt::format("--protocol {} needs --mesh PATH/base.obj (MakeHuman's base mesh)", protocol));
    assets.human_mesh = std::make_shared<const sim::HumanMesh>(sim::loadMakeHuman(mesh_path));
  }
  fs::create_directories(out);
  const int n = protocol == "paper16" ? std::min(count, 16) : count;
  for (int i = 0; i < n; ++i) {
    const sim::Sample s = sim::generateScene(protocol, i, seed, assets);
    const std::string stem = fmt::format("{}_{:05d}", protocol, i);
    io::savePcd((fs::path(out) / (stem + ".pcd")).string(), s.cloud.points, s.cloud.width, s.cloud.height,
                s.cloud.rings);
    std::ofstream((fs::path(out) / (stem + ".json")).string()) << io::truthJson(s.truth).dump(2) << "\n";
    progress(i + 1, n);
  }
  std::cerr << fmt::format("gppc sim: wrote {} {} scenes (seed {}) to {}\n", n, protocol, seed, out);
  return 0;
}

void printTable(const eval::Report& r) {
  const auto row = [](const std::string& name, const eval::Metrics& m) {
    std::cout << fmt::format("{:<22} {:>6} {:>5} {:>5} {:>5} {:>6.3f} {:>6.3f} {:>6.3f} {:>6.3f} {:>7.3f} {:>7.1f} {:>6.3f} {:>6.3f}\n",
                             name, m.scenes, m.tp, m.fp, m.fn, m.precision, m.recall, m.f1,
                             m.average_precision, m.center_error_median, m.axis_error_median,
                             m.head_accuracy, m.fp_per_scene);
  };
  std::cout << fmt::format("{:<22} {:>6} {:>5} {:>5} {:>5} {:>6} {:>6} {:>6} {:>6} {:>7} {:>7} {:>6} {:>6}\n", "group",
                           "scenes", "tp", "fp", "fn", "prec", "recall", "f1", "AP", "ctr_m", "axis°", "head", "fp/sc");
  row("overall", r.overall);
  for (const auto& [title, group] : {std::pair{"sensor", &r.by_sensor}, {"pitch", &r.by_pitch},
                                     {"pose", &r.by_pose}, {"visible", &r.by_visibility},
                                     {"range", &r.by_range}})
    for (const auto& [k, m] : *group) row(fmt::format("{}:{}", title, k), m);
}

int runEval(const std::string& gt_dir, const std::string& detections_path,
            const std::string& config_path, const std::string& json_out, const std::string& sheet,
            float match_distance, float min_visible) {
  if (!fs::is_directory(gt_dir)) throw std::runtime_error(fmt::format("{}: not a directory", gt_dir));
  std::vector<fs::path> truths;
  for (const auto& e : fs::directory_iterator(gt_dir))
    if (e.path().extension() == ".json") truths.push_back(e.path());
  std::sort(truths.begin(), truths.end());
  if (truths.empty()) throw std::runtime_error(fmt::format("{}: no ground-truth .json files", gt_dir));

  std::map<std::string, std::vector<eval::DetectionRecord>> given;
  if (!detections_path.empty()) {
    std::ifstream in(detections_path);
    if (!in) throw std::runtime_error(fmt::format("{}: cannot open detections", detections_path));
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      if (line.empty()) continue;
      try {
        const auto j = nlohmann::json::parse(line);
        given[fs::path(j.at("input").get<std::string>()).stem().string()] = io::detectionsFromJson(j);
      } catch (const std::exception& e) {
        throw std::runtime_error(fmt::format("{}:{}: {}", detections_path, n, e.what()));
      }
    }
  }
  const DetectorConfig config = io::configFrom(config_path);
  std::optional<Detector> detector;
  if (detections_path.empty() || !sheet.empty()) detector.emplace(config);

  std::vector<eval::SceneRecord> records;
  for (std::size_t i = 0; i < truths.size(); ++i) {
    eval::SceneRecord rec;
    rec.id = truths[i].stem().string();
    std::ifstream in(truths[i]);
    rec.truth = io::truthFromJson(nlohmann::json::parse(in));
    if (detections_path.empty()) {
      const auto cloud = io::loadCloud((truths[i].parent_path() / (rec.id + ".pcd")).string(), std::nullopt);
      for (const Casualty& c : detector->detect(cloud.view()).casualties)
        rec.detections.push_back({c.score, c.center, c.head, c.feet});
    } else {
      rec.detections = given[rec.id];
    }
    records.push_back(std::move(rec));
    progress(i + 1, truths.size());
  }
  eval::EvalConfig ec;
  ec.match_distance = match_distance;
  ec.min_visible = min_visible;
  const eval::Report report = eval::evaluate(records, ec);
  printTable(report);
  if (!json_out.empty()) std::ofstream(json_out) << io::reportJson(report).dump(2) << "\n";
  if (!sheet.empty()) {
    std::vector<cv::Mat> tiles;
    std::vector<std::string> captions;
    for (const auto& f : report.failures) {
      if (tiles.size() >= 16) break;
      const auto cloud = io::loadCloud((fs::path(gt_dir) / (f.id + ".pcd")).string(), std::nullopt);
      tiles.push_back(io::drawGridMap(detector->detect(cloud.view())));
      captions.push_back(fmt::format("{} {} {} {:.2f}", f.id, f.kind, f.what, f.score));
    }
    if (!tiles.empty()) io::writePng(sheet, io::contactSheet(tiles, captions));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gppc: finds people lying on the ground in 3D point clouds"};
  app.set_version_flag("--version", std::string("gppc ") + GPPC_VERSION);
  app.require_subcommand(1);

  std::vector<std::string> inputs;
  std::string config_path, png_dir, intrinsics;
  auto* detect = app.add_subcommand("detect", "detect casualties; one JSON line per input");
  detect->add_option("--config", config_path, "YAML config (keys of DetectorConfig)");
  detect->add_option("--png", png_dir, "write a grid-map picture per input into this folder");
  detect->add_option("--intrinsics", intrinsics, "fx,fy,cx,cy[,depth_scale] for depth PNGs");
  detect->add_option("INPUT", inputs, "PCD, PLY or 16-bit depth PNG files")->required();

  std::string protocol = "random", out_dir, mesh_path;
  int count = 100;
  std::uint64_t seed = 1;
  auto* simc = app.add_subcommand("sim", "render scenes with ground truth (PCD + JSON each)");
  simc->add_option("--protocol", protocol, "paper16, random, negatives, lidar, makehuman or makehuman_lidar")
      ->check(CLI::IsMember(sim::protocolNames()));
  simc->add_option("--count", count, "number of scenes")->check(CLI::Range(1, 1000000));
  simc->add_option("--seed", seed, "seed of the scene draws");
  simc->add_option("--out", out_dir, "output folder")->required();
  simc->add_option("--mesh", mesh_path,
                   "makehuman*: MakeHuman's base.obj (../shared/data/makehuman-basemesh/base.obj)");

  std::string gt_dir, detections_path, json_out, sheet;
  float match_distance = 0.4f, min_visible = 0.5f;
  auto* evalc = app.add_subcommand("eval", "score detections against simulator ground truth");
  evalc->add_option("--gt", gt_dir, "folder of ground-truth JSON (and PCD) files")->required();
  evalc->add_option("DETECTIONS", detections_path, "JSONL from gppc detect; else run the detector");
  evalc->add_option("--config", config_path, "YAML config for the detector");
  evalc->add_option("--json", json_out, "write the report as JSON here");
  evalc->add_option("--sheet", sheet, "write a PNG contact sheet of the worst failures here");
  evalc->add_option("--match-distance", match_distance, "centres closer than this match [m]")
      ->check(CLI::PositiveNumber);
  evalc->add_option("--min-visible", min_visible, "people less visible are don't-care [0..1]")
      ->check(CLI::Range(0.0f, 1.0f));

  std::string bank_out;
  float cell = DetectorConfig{}.grid.cell_size;
  auto* templates = app.add_subcommand("templates", "write the default template bank");
  templates->add_option("--out", bank_out, "bank file to write")->required();
  templates->add_option("--cell-size", cell, "cell size [m]")->check(CLI::Range(0.005f, 0.2f));
  templates->add_option("--png", png_dir, "also write a picture of each template here");
  std::vector<float> statures;
  templates->add_option("--statures", statures, "body heights of the templates [m] (default 1.62 1.85)")
      ->check(CLI::Range(0.5f, 2.5f));

  auto* config = app.add_subcommand("config", "print the config (defaults, or --config FILE) as YAML");
  config->add_option("--config", config_path, "YAML config to read");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (*detect) return runDetect(inputs, config_path, png_dir, intrinsics);
    if (*simc) return runSim(protocol, count, seed, out_dir, mesh_path);
    if (*evalc)
      return runEval(gt_dir, detections_path, config_path, json_out, sheet, match_distance, min_visible);
    if (*templates) {
      const TemplateBank bank = makeDefaultTemplateBank(cell, statures);
      saveTemplateBank(bank, bank_out);
      if (!png_dir.empty()) {
        fs::create_directories(png_dir);
        for (const auto& t : bank.templates) {
          cv::Mat img(t.rows, t.cols, CV_8UC1);
          for (int r = 0; r < t.rows; ++r)
            for (int c = 0; c < t.cols; ++c)
              img.at<uchar>(t.rows - 1 - r, c) =
                  static_cast<uchar>(std::min(255.0f, t.height[static_cast<std::size_t>(r) * t.cols + c] * 600.0f));
          io::writePng((fs::path(png_dir) / (t.name + ".png")).string(), img);
        }
      }
      std::cerr << fmt::format("gppc templates: wrote {} templates to {}\n", bank.templates.size(), bank_out);
      return 0;
    }
    if (*config) {
      std::cout << io::configToYaml(io::configFrom(config_path));
      return 0;
    }
  } catch (const std::exception& e) {
    std::cerr << "gppc: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
