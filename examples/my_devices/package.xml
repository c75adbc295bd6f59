<?xml version="1.0"?>
<package format="2">
  <name>my_devices</name>
  <version>0.1.0</version>
  <description>An example of device types in a package of one's own, in a workspace overlaying the emulator's: one C++ (blinker) and one Python (tally).</description>
  <maintainer email="factory-emulator@example.org">Factory emulator developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>emulator</depend>
</package>
