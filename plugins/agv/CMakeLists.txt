# The AGV: the drive logic (no ROS, unit-tested) and the device plugin.
emulator_plugin_logic(NAME agv_drive SOURCES drive.cpp)
emulator_plugin(NAME agv SOURCES agv_device.cpp LINK agv_drive)
