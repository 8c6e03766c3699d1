// A rendered scene for the ROS tests, behind a C++17 interface (the tests that include ROS
// messages are C++17; the simulator is C++20).
#pragma once

#include "detect_bridge.hpp"

namespace gppc::rostest {

struct RosTestScene {
  bridge::Points cloud;                            ///< organized 640 x 480
  bridge::Vec3 center{}, head{}, feet{}, floor_normal{};  ///< the one person's ground truth
};

/// paper16 scene `index` (seed 1) and its ground truth.
[[nodiscard]] RosTestScene paper16Scene(int index);

}  // namespace gppc::rostest
