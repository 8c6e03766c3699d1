// Between ROS 1 messages and gppc: a sensor_msgs/PointCloud2 in, the casualties out as a
// geometry_msgs/PoseArray (for a planner), a visualization_msgs/MarkerArray (for RViz) and
// the JSON line of `gppc detect` (every field). Everything stays in the cloud's frame.
// Built as C++17 (see detect_bridge.hpp): it sees gppc only through the bridge's types.
#pragma once

#include <geometry_msgs/PoseArray.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Header.h>
#include <visualization_msgs/MarkerArray.h>

#include <cstdint>
#include <string>
#include <vector>

#include "detect_bridge.hpp"

namespace gppc::rosio {

/// A PointCloud2's points, with its organisation and its `ring` field if it has one. Reads fields x, y, z (FLOAT32 or FLOAT64) and an optional integer `ring`. Throws
/// std::runtime_error with a one-line reason for a missing or non-float coordinate, a
/// big-endian cloud, or a data block shorter than its header says.
[[nodiscard]] bridge::Points fromPointCloud2(const sensor_msgs::PointCloud2& msg);

/// One pose per casualty: at its centre on the floor, x toward the head, z the floor's normal
/// (toward the sensor), y = z cross x. Strongest first, as the result lists them.
[[nodiscard]] geometry_msgs::PoseArray toPoseArray(const bridge::Result& result,
                                                   const std_msgs::Header& header);

/// RViz markers: first a DELETEALL (the last frame's markers go), then per casualty a box of
/// its footprint (length x width x 0.2 m, on the floor), an arrow feet -> head, a sphere at
/// the head and its score as text.
[[nodiscard]] visualization_msgs::MarkerArray toMarkers(const bridge::Result& result,
                                                        const std_msgs::Header& header);

}  // namespace gppc::rosio
