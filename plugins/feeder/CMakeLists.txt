# The vibrating feeder and its barriers: the vibration (no ROS, unit-tested) and the devices.
emulator_plugin_logic(NAME feeder_vibration SOURCES vibration.cpp)
emulator_plugin(NAME feeder SOURCES feeder.cpp LINK feeder_vibration)
