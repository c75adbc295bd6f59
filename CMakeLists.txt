# The project's CMake entry point: the whole project (the catkin workspace's packages: the
# emulator, its device plugins, the external nodes, the tests and benchmarks) in one build,
#
#     cmake -S . -B build && cmake --build build        # devel space: build/catkin/devel
#     cmake --install build                              # runs the catkin install (CMAKE_INSTALL_PREFIX)
#
# beside scripts/build (catkin_make in catkin_ws/, which the README's commands use). Both give
# catkin Debian's ROS Python (/usr/bin/python3), as the workspace needs.
cmake_minimum_required(VERSION 3.16)
project(factory_emulator NONE)
include(ExternalProject)

set(catkin_build "${CMAKE_BINARY_DIR}/catkin")
ExternalProject_Add(catkin_workspace
  SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/catkin_ws/src"
  BINARY_DIR "${catkin_build}"
  CMAKE_ARGS -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3
             -DCATKIN_ENABLE_TESTING=ON -DCATKIN_DEVEL_PREFIX=${catkin_build}/devel
             -DCMAKE_INSTALL_PREFIX=${CMAKE_INSTALL_PREFIX}
  BUILD_COMMAND ${CMAKE_COMMAND} --build "${catkin_build}" --target all tests
  INSTALL_COMMAND ""
  BUILD_ALWAYS ON)
install(CODE "execute_process(COMMAND \"${CMAKE_COMMAND}\" --build \"${catkin_build}\" --target install RESULT_VARIABLE rc)
              if(rc)
                message(FATAL_ERROR \"the catkin install failed\")
              endif()")
