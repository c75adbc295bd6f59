# agv_tracker: what the camera sees and reports (no ROS, unit-tested) and the device.
emulator_plugin_logic(NAME agv_sighting SOURCES sighting.cpp)
emulator_plugin(NAME agv_tracker SOURCES agv_tracker.cpp LINK agv_sighting)
