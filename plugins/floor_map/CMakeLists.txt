# The floor map: its grid (no ROS, unit-tested as a property) and the device that publishes it.
emulator_plugin_logic(NAME floor_raster SOURCES raster.cpp)
emulator_plugin(NAME floor_map SOURCES floor_map.cpp LINK floor_raster)
