# laser_scanner: the sweep (no ROS, unit-tested against geometry) and the device.
emulator_plugin_logic(NAME laser_sweep SOURCES scan.cpp)
emulator_plugin(NAME laser_scanner SOURCES laser_scanner.cpp LINK laser_sweep)
