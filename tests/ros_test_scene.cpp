#include "ros_test_scene.hpp"

#include "gppc/sim/generate.hpp"

namespace gppc::rostest {

RosTestScene paper16Scene(int index) {
  const sim::Sample s = sim::generateScene("paper16", index, 1);
  const auto vec = [](const Point3f& p) { return bridge::Vec3{p.x(), p.y(), p.z()}; };
  RosTestScene out;
  out.cloud.points = s.cloud.points;
  out.cloud.width = s.cloud.width;
  out.cloud.height = s.cloud.height;
  const sim::PersonTruth& gt = s.truth.people.at(0);
  out.center = vec(gt.center), out.head = vec(gt.head), out.feet = vec(gt.feet);
  out.floor_normal = vec(s.truth.floor.normal);
  return out;
}

}  // namespace gppc::rostest
