<?xml version="1.0"?>
<package format="2">
  <name>production_control</name>
  <version>0.1.0</version>
  <description>The demonstrator plant's production control: cooperating rospy nodes (order
    manager, CNC cell controllers, loading-robot controllers, AGV dispatcher, unloading-robot
    controllers, PnF controller, device reservations) that see only the devices' ROS interfaces
    and the robots' motion control, so they run unchanged on the emulated or the real plant.</description>
  <maintainer email="dev@factory-emulator.invalid">Factory emulator developers</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <depend>rospy</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>emulator_msgs</depend>
  <depend>motion_control</depend>
  <exec_depend>agv_navigation</exec_depend>
</package>
