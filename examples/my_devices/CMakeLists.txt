cmake_minimum_required(VERSION 3.16)
project(my_devices)
# The emulator package brings the device contract's headers, its core library and the CMake
# functions emulator_plugin() and emulator_python_devices().
find_package(catkin REQUIRED COMPONENTS roscpp std_msgs emulator)
catkin_package()

emulator_plugin(NAME blinker SOURCES src/blinker.cpp)   # -> <devel>/lib/emulator_plugins
emulator_python_devices(python_devices/tally)           # -> <devel>/share/emulator_python_devices
