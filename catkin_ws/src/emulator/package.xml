<?xml version="1.0"?>
<package format="2">
  <name>emulator</name>
  <version>0.1.0</version>
  <description>Headless, real-time emulator of production devices: an ODE world with device plugins
    (native C++ and embedded Python) behind ROS interfaces.</description>
  <maintainer email="dev@factory-emulator.invalid">Factory emulator developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>rospy</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>trajectory_msgs</depend>
  <depend>emulator_msgs</depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <test_depend>rostest</test_depend>
</package>
