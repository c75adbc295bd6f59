# The emulator's core (catkin_ws/src/emulator/src/core) and its unit tests, built with no ROS at
# all: no catkin, no ROS include directory, no ROS library. That the core builds here is the
# check that it stays free of ROS (scripts/check-core runs it); with -DSANITIZE=thread (or
# address, undefined) the unit tests run under a sanitizer.
cmake_minimum_required(VERSION 3.16)
project(emulator_core_only CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-missing-field-initializers)
# unity batches, as in the catkin build (its CMakeLists says why); the core in two of 9
set(CMAKE_UNITY_BUILD ON)
set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
set(SANITIZE "" CACHE STRING "a sanitizer for the core and its tests: thread, address or undefined")
if(SANITIZE)
  add_compile_options(-fsanitize=${SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${SANITIZE})
endif()

get_filename_component(REPO "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(EMU "${REPO}/catkin_ws/src/emulator")
find_package(embree 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)

file(GLOB core_sources CONFIGURE_DEPENDS "${EMU}/src/core/*.cpp")
add_library(emulator_core SHARED ${core_sources})
set_target_properties(emulator_core PROPERTIES UNITY_BUILD_BATCH_SIZE 9)
target_include_directories(emulator_core PUBLIC "${EMU}/include" ${EIGEN3_INCLUDE_DIR} ${EMBREE_INCLUDE_DIRS})
target_link_libraries(emulator_core PUBLIC yaml-cpp PkgConfig::ODE ${EMBREE_LIBRARIES} dl Threads::Threads)
target_compile_definitions(emulator_core PRIVATE EMULATOR_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/plugins")

file(GLOB unit_sources CONFIGURE_DEPENDS "${REPO}/test/unit/test_*.cpp")
add_executable(core_unit_tests ${unit_sources})
target_link_libraries(core_unit_tests emulator_core GTest::gtest GTest::gtest_main)
target_compile_definitions(core_unit_tests PRIVATE EMULATOR_TEST_DIR="${REPO}/test" EMULATOR_MODELS_DIR="${REPO}/models"
  EMULATOR_PLUGIN_BUILD_DIR="${CMAKE_CURRENT_BINARY_DIR}/plugins")
