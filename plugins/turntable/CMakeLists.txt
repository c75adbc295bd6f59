emulator_plugin(NAME turntable SOURCES turntable.cpp)
