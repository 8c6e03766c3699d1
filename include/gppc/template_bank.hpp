// Body templates for matching: footprints with expected heights, made from the body model.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "gppc/body_model.hpp"

namespace gppc {

/// One body shape seen from above. Cell (col, row) is at body-frame (x, y) =
/// ((col - cols/2) * cell, (row - rows/2) * cell): the origin (the footprint's centroid) is
/// the centre cell, +x points from the feet toward the head when straight.
struct BodyTemplate {
  std::string name;
  int cols = 0, rows = 0;
  std::vector<float> height;  ///< expected top height [m], 0 outside the body; row-major
  Eigen::Vector2f head = Eigen::Vector2f::Zero();  ///< head point, body frame [m]
  Eigen::Vector2f feet = Eigen::Vector2f::Zero();  ///< feet point, body frame [m]
  float length = 0.0f;  ///< footprint extent along feet->head [m]
  float width = 0.0f;   ///< footprint extent across it [m]
  [[nodiscard]] int area() const;
};

struct TemplateBank {
  float cell_size = 0.02f;  ///< [m]
  std::vector<BodyTemplate> templates;
};

/// A template from a posed body: its footprint rasterized at `cell` and centred on its
/// centroid. `mirror` reflects it (y -> -y): a body on its other side.
[[nodiscard]] BodyTemplate makeTemplate(const PosedBody& body, float cell, std::string name,
                                        bool mirror = false);
/// The same from a footprint already rasterized (its cell is the template's) and the head
/// and feet points in the footprint's frame.
[[nodiscard]] BodyTemplate makeTemplate(const Footprint& footprint, const Eigen::Vector2f& head,
                                        const Eigen::Vector2f& feet, std::string name,
                                        bool mirror = false);

/// The default bank: every standard pose, its mirror image where the pose is not symmetric,
/// at each of the statures [m] (empty: 1.62 m and 1.85 m). Throws InvalidArgument for a
/// stature outside [0.5, 2.5] m.
[[nodiscard]] TemplateBank makeDefaultTemplateBank(float cell, std::span<const float> statures = {});

/// Text format (`gppc-template-bank 1`): cell size, then per template its name, size, head,
/// feet, footprint size and heights in millimetres. Errors throw std::runtime_error naming the
/// file and the line.
void saveTemplateBank(const TemplateBank& bank, const std::string& path);
[[nodiscard]] TemplateBank loadTemplateBank(const std::string& path);

}  // namespace gppc
