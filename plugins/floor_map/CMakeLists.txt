emulator_plugin(NAME floor_map SOURCES floor_map.cpp)
