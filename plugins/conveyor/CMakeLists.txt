# The power-and-free conveyor: the line logic (no ROS, unit-tested) and the device plugin.
emulator_plugin_logic(NAME pnf_line SOURCES track.cpp line.cpp)
emulator_plugin(NAME conveyor SOURCES devices.cpp LINK pnf_line)
