<?xml version="1.0"?>
<!-- For ROS 1 tools (roslaunch, rosrun, rospack): after installing with CMake, with the
     install prefix on CMAKE_PREFIX_PATH and its share folder on ROS_PACKAGE_PATH. The build is
     plain CMake. -->
<package format="2">
  <name>gppc</name>
  <version>0.1.0</version>
  <description>Casualty detection (people lying on the ground) in 3D point clouds by ground-plane projection and rotated template matching.</description>
  <maintainer email="gppc@example.org">gppc developers</maintainer>
  <!-- The project has not chosen a license yet; this tag is required by the format. -->
  <license>TBD</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
  <depend>visualization_msgs</depend>
  <export>
    <build_type>cmake</build_type>
  </export>
</package>
