#include "gppc/template_bank.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

namespace gppc {

int BodyTemplate::area() const {
  return static_cast<int>(std::count_if(height.begin(), height.end(), [](float h) { return h > 0; }));
}

BodyTemplate makeTemplate(const PosedBody& body, float cell, std::string name, bool mirror) {
  return makeTemplate(rasterizeFootprint(body.capsules, cell), body.head, body.feet, std::move(name), mirror);
}

BodyTemplate makeTemplate(const Footprint& fp, const Eigen::Vector2f& head,
                          const Eigen::Vector2f& feet, std::string name, bool mirror) {
  const float cell = fp.cell;
  const Eigen::Vector2f centroid = fp.centroid();
  BodyTemplate t;
  t.name = std::move(name);
  // Square-ish canvas centred on the centroid, large enough for the whole footprint.
  float reach_x = 0.0f, reach_y = 0.0f;
  for (int r = 0; r < fp.rows; ++r)
    for (int c = 0; c < fp.cols; ++c)
      if (fp.height[static_cast<std::size_t>(r) * fp.cols + c] > 0.0f) {
        const Eigen::Vector2f q = fp.lo + Eigen::Vector2f(c + 0.5f, r + 0.5f) * cell - centroid;
        reach_x = std::max(reach_x, std::abs(q.x()));
        reach_y = std::max(reach_y, std::abs(q.y()));
      }
  t.cols = 2 * static_cast<int>(std::ceil(reach_x / cell)) + 3;
  t.rows = 2 * static_cast<int>(std::ceil(reach_y / cell)) + 3;
  t.height.assign(static_cast<std::size_t>(t.cols) * t.rows, 0.0f);
  const float flip = mirror ? -1.0f : 1.0f;
  for (int r = 0; r < t.rows; ++r)
    for (int c = 0; c < t.cols; ++c) {
      const Eigen::Vector2f q((c - t.cols / 2) * cell, flip * (r - t.rows / 2) * cell);
      const Eigen::Vector2f src = (q + centroid - fp.lo) / cell;
      const int sc = static_cast<int>(std::floor(src.x())), sr = static_cast<int>(std::floor(src.y()));
      if (sc < 0 || sr < 0 || sc >= fp.cols || sr >= fp.rows) continue;
      t.height[static_cast<std::size_t>(r) * t.cols + c] =
          fp.height[static_cast<std::size_t>(sr) * fp.cols + sc];
    }
  const auto toBody = [&](const Eigen::Vector2f& p) {
    const Eigen::Vector2f q = p - centroid;
    return Eigen::Vector2f(q.x(), flip * q.y());
  };
  t.head = toBody(head);
  t.feet = toBody(feet);
  Eigen::Vector2f axis = t.head - t.feet;
  axis = axis.norm() > 1e-3f ? axis.normalized() : Eigen::Vector2f::UnitX();
  const Eigen::Vector2f across(-axis.y(), axis.x());
  float lo_a = 1e9f, hi_a = -1e9f, lo_c = 1e9f, hi_c = -1e9f;
  for (int r = 0; r < t.rows; ++r)
    for (int c = 0; c < t.cols; ++c)
      if (t.height[static_cast<std::size_t>(r) * t.cols + c] > 0.0f) {
        const Eigen::Vector2f q((c - t.cols / 2) * cell, (r - t.rows / 2) * cell);
        lo_a = std::min(lo_a, axis.dot(q)), hi_a = std::max(hi_a, axis.dot(q));
        lo_c = std::min(lo_c, across.dot(q)), hi_c = std::max(hi_c, across.dot(q));
      }
  t.length = hi_a - lo_a + cell;
  t.width = hi_c - lo_c + cell;
  return t;
}

TemplateBank makeDefaultTemplateBank(float cell, std::span<const float> statures) {
  static constexpr float kDefaultStatures[] = {1.62f, 1.85f};
  if (statures.empty()) statures = kDefaultStatures;
  TemplateBank bank;
  bank.cell_size = cell;
  for (const float stature : statures) {
    if (!(stature >= 0.5f && stature <= 2.5f))
      throw InvalidArgument(fmt::format("template stature must be in [0.5, 2.5] m, got {}", stature));
    const BodyShape shape{stature, 1.0f};
    for (const BodyPose& pose : standardPoses()) {
      const PosedBody body = poseBody(shape, pose);
      const std::string name = fmt::format("{}_{:.0f}", pose.name, stature * 100);
      bank.templates.push_back(makeTemplate(body, cell, name));
      // A body on its other side, or with the limbs the other way, is the mirror image.
      // Left-right differences under 20 degrees are within the matcher's tolerance.
      const auto differ = [](const float (&a)[2]) { return std::abs(a[0] - a[1]) >= 20.0f; };
      const bool asymmetric = differ(pose.shoulder) || differ(pose.elbow) || differ(pose.hip) ||
                              differ(pose.knee);
      if (pose.lying == Lying::kSide || asymmetric)
        bank.templates.push_back(makeTemplate(body, cell, name + "_mirrored", true));
    }
  }
  return bank;
}

void saveTemplateBank(const TemplateBank& bank, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(fmt::format("{}: cannot open for writing", path));
  out << "gppc-template-bank 1\n";
  out << fmt::format("cell_size {}\ntemplates {}\n", bank.cell_size, bank.templates.size());
  for (const auto& t : bank.templates) {
    out << fmt::format("template {} {} {} {} {} {} {} {} {}\n", t.name, t.cols, t.rows, t.head.x(),
                       t.head.y(), t.feet.x(), t.feet.y(), t.length, t.width);
    for (int r = 0; r < t.rows; ++r) {
      for (int c = 0; c < t.cols; ++c)
        out << (c ? " " : "")
            << static_cast<int>(std::lround(t.height[static_cast<std::size_t>(r) * t.cols + c] * 1000));
      out << '\n';
    }
  }
  if (!out) throw std::runtime_error(fmt::format("{}: write failed", path));
}

TemplateBank loadTemplateBank(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open template bank", path));
  int line_no = 0;
  std::string line;
  const auto fail = [&](const std::string& what) {
    return std::runtime_error(fmt::format("{}:{}: {}", path, line_no, what));
  };
  const auto next = [&]() -> std::istringstream {
    if (!std::getline(in, line)) throw fail("unexpected end of file");
    ++line_no;
    return std::istringstream(line);
  };
  if (next().str() != "gppc-template-bank 1") throw fail("not a gppc template bank (version 1)");
  TemplateBank bank;
  std::string key;
  std::size_t count = 0;
  if (!(next() >> key >> bank.cell_size) || key != "cell_size" || !(bank.cell_size > 0))
    throw fail("expected 'cell_size <metres>'");
  if (!(next() >> key >> count) || key != "templates" || count == 0 || count > 10000)
    throw fail("expected 'templates <count>'");
  for (std::size_t i = 0; i < count; ++i) {
    BodyTemplate t;
    auto header = next();
    if (!(header >> key >> t.name >> t.cols >> t.rows >> t.head.x() >> t.head.y() >> t.feet.x() >>
          t.feet.y() >> t.length >> t.width) ||
        key != "template" || t.cols <= 0 || t.rows <= 0 || t.cols > 4096 || t.rows > 4096)
      throw fail("expected 'template <name> <cols> <rows> <head> <feet> <length> <width>'");
    t.height.resize(static_cast<std::size_t>(t.cols) * t.rows);
    for (int r = 0; r < t.rows; ++r) {
      auto row = next();
      for (int c = 0; c < t.cols; ++c) {
        int mm = 0;
        if (!(row >> mm) || mm < 0 || mm > 3000) throw fail("bad height value");
        t.height[static_cast<std::size_t>(r) * t.cols + c] = static_cast<float>(mm) / 1000.0f;
      }
    }
    if (t.area() == 0) throw fail(fmt::format("template {} is empty", t.name));
    bank.templates.push_back(std::move(t));
  }
  return bank;
}

}  // namespace gppc
