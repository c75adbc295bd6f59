<?xml version="1.0"?>
<package format="2">
  <name>motion_control</name>
  <version>0.1.0</version>
  <description>Robot motion control outside the emulator, like the paper's PyMoCo: task-space and
    joint-space interpolation, batched kinematics from the arm's URDF and a damped least squares
    inverse, sending joint targets to each robot's low-level controller over its UDP protocol.
    One process drives many arms; actionlib servers per arm (move, pick_place). Runs unchanged
    against a real controller that speaks the same protocol.</description>
  <maintainer email="dev@factory-emulator.invalid">Factory emulator developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_depend>pybind11-dev</build_depend>
  <build_depend>eigen</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <depend>rospy</depend>
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>tf2_ros</depend>
  <exec_depend>emulator_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
</package>
