// gppc_node: the detector as a ROS 1 node.
//
//   subscribes  points                   sensor_msgs/PointCloud2 (remap it to the sensor's topic)
//   publishes   ~casualties              geometry_msgs/PoseArray, one pose per casualty (x to the head)
//               ~markers                 visualization_msgs/MarkerArray for RViz
//               ~detections              std_msgs/String, the JSON line of `gppc detect`
//   parameters  ~config (string, "")     YAML config as for `gppc detect --config`
//
// Everything is published in the cloud's frame with the cloud's stamp. A frame that arrives
// while the last one is still being processed waits in a queue of one: old frames are dropped,
// never processed late.
#include <geometry_msgs/PoseArray.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>
#include <visualization_msgs/MarkerArray.h>

#include <memory>

#include "detect_bridge.hpp"
#include "ros_conversions.hpp"

namespace {

class Node {
 public:
  Node(ros::NodeHandle& nh, ros::NodeHandle& pnh, const std::string& config_path)
      : detector_(config_path),
        poses_(pnh.advertise<geometry_msgs::PoseArray>("casualties", 1)),
        markers_(pnh.advertise<visualization_msgs::MarkerArray>("markers", 1)),
        json_(pnh.advertise<std_msgs::String>("detections", 1)),
        cloud_(nh.subscribe("points", 1, &Node::onCloud, this)) {}

 private:
  void onCloud(const sensor_msgs::PointCloud2ConstPtr& msg) {
    gppc::bridge::Result result;
    try {
      result = detector_.detect(gppc::rosio::fromPointCloud2(*msg), msg->header.frame_id);
    } catch (const std::exception& e) {
      ROS_ERROR_THROTTLE(5.0, "gppc: %s", e.what());
      return;
    }
    if (!result.ground_found) ROS_WARN_THROTTLE(5.0, "gppc: no floor: %s", result.ground_reason.c_str());
    poses_.publish(gppc::rosio::toPoseArray(result, msg->header));
    markers_.publish(gppc::rosio::toMarkers(result, msg->header));
    std_msgs::String line;
    line.data = result.json;
    json_.publish(line);
  }

  gppc::bridge::Detector detector_;
  ros::Publisher poses_, markers_, json_;
  ros::Subscriber cloud_;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "gppc");
  ros::NodeHandle nh, pnh("~");
  std::string config_path;
  pnh.param<std::string>("config", config_path, "");
  std::unique_ptr<Node> node;
  try {
    node = std::make_unique<Node>(nh, pnh, config_path);
  } catch (const std::exception& e) {
    ROS_FATAL("gppc: %s", e.what());
    return 1;
  }
  ros::spin();
  return 0;
}
