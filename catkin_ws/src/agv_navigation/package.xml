<?xml version="1.0"?>
<package format="2">
  <name>agv_navigation</name>
  <version>0.1.0</version>
  <description>AGV navigation outside the emulator, talking only ROS: an OMPL path planner over the
    plant's floor map, and a path follower that drives an AGV's cmd_vel from its localizer and docks.
    Runs unchanged against real AGVs.</description>
  <maintainer email="dev@factory-emulator.invalid">Factory emulator developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>rospy</depend>
  <depend>nav_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>emulator_msgs</depend>
  <exec_depend>tf2_ros</exec_depend>
</package>
