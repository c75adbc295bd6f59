cmake_minimum_required(VERSION 3.16)
project(emulator)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-missing-field-initializers)
# Unity builds: a target's sources are compiled in batches of up to 8, one compiler run each.
# Most of a source's compile time here is the headers it shares with its neighbours (ROS's,
# yaml-cpp's, pybind11's, gtest's) and their templates, read and instantiated once per batch:
# this cut the project's compile time by nearly half on CI's two cores. The price: the sources
# of a target share one scope per batch, so file-local helpers need names of their own
# (scripts/check-unity-names). While editing one file, -DEMULATOR_UNITY_BUILD=OFF recompiles
# only that file.
option(EMULATOR_UNITY_BUILD "compile each target's sources in unity batches" ON)
set(CMAKE_UNITY_BUILD ${EMULATOR_UNITY_BUILD})
set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)

# The repository around the catkin workspace: plugins/, python_devices/, models/, test/.
get_filename_component(EMULATOR_REPO_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../../.." ABSOLUTE)

find_package(catkin REQUIRED COMPONENTS roscpp rospy std_msgs std_srvs geometry_msgs diagnostic_msgs
  visualization_msgs rosgraph_msgs tf2_msgs nav_msgs sensor_msgs trajectory_msgs emulator_msgs)
# Debian's ROS Python is /usr/bin/python3; the interpreter we embed must be the same one.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
find_package(pybind11 REQUIRED)
find_package(embree 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)

catkin_python_setup()
# What a device plugin of another package needs: the contract's headers (the core's and the ROS
# side's), the core library, Eigen (poses), and emulator_plugin() (cmake/emulator-extras.cmake).
catkin_package(INCLUDE_DIRS include include_ros LIBRARIES emulator_core CATKIN_DEPENDS roscpp emulator_msgs
  DEPENDS EIGEN3 CFG_EXTRAS emulator-extras.cmake)

set(EMULATOR_PLUGIN_DIR "${CATKIN_DEVEL_PREFIX}/lib/emulator/plugins")
set(EMULATOR_ROS_INCLUDE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/include_ros")  # the ROS side of the device contract
set(EMULATOR_PYTHON_DIRS "${EMULATOR_REPO_ROOT}/python_devices")
set(EMULATOR_PYTHON_PACKAGE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/python")

# --- the core: world, scenes, devices, frame. No ROS in here. --------------------------------
add_library(emulator_core SHARED
  src/core/pose.cpp src/core/shape.cpp src/core/mesh_io.cpp src/core/params.cpp src/core/scene.cpp
  src/core/world.cpp src/core/ode_memory.cpp src/core/ray_mirror.cpp src/core/line_file.cpp src/core/event_log.cpp src/core/perf_log.cpp
  src/core/emulator.cpp src/core/emulator_add.cpp src/core/emulator_faults.cpp src/core/io_points.cpp src/core/plugin_loader.cpp src/core/pacer.cpp src/core/lockstep.cpp src/core/lockstep_udp.cpp src/core/thread_priority.cpp src/core/workpieces.cpp
  src/core/entity_table.cpp)
target_include_directories(emulator_core PUBLIC include ${EIGEN3_INCLUDE_DIR})
target_include_directories(emulator_core PUBLIC ${EMBREE_INCLUDE_DIRS})
target_link_libraries(emulator_core PUBLIC yaml-cpp PkgConfig::ODE ${EMBREE_LIBRARIES} dl pthread)
target_compile_definitions(emulator_core PRIVATE EMULATOR_PLUGIN_DIR="${EMULATOR_PLUGIN_DIR}")
# Everything else waits for the core: two batches of equal size keep both cores busy.
set_target_properties(emulator_core PROPERTIES UNITY_BUILD_BATCH_SIZE 10)

# --- embedded CPython for Python devices ------------------------------------------------------
add_library(emulator_python SHARED src/python/python_host.cpp src/python/core_module.cpp)
target_link_libraries(emulator_python PUBLIC emulator_core pybind11::embed)
target_compile_definitions(emulator_python PRIVATE
  EMULATOR_PYTHON_DIRS="${EMULATOR_PYTHON_DIRS}"
  EMULATOR_PYTHON_PACKAGE_DIR="${EMULATOR_PYTHON_PACKAGE_DIR}"
  EMULATOR_DEVEL_PYTHON_DIR="${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_PYTHON_DESTINATION}"
  PYTHON_PROGRAM="${Python3_EXECUTABLE}"
  PYBIND11_DETAILED_ERROR_MESSAGES)

# --- the ROS node -------------------------------------------------------------------------------
include_directories(include include_ros ${catkin_INCLUDE_DIRS})
# The ROS side of the device contract, precompiled once for the plugins and the bridge: ros/ros.h
# alone is 240,000 lines and was half of a small plugin's compile time. Those targets reuse this
# header (same flags: position-independent, the package's standard and warnings).
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/plugin_pch.cpp" "// the anchor of the ROS side's precompiled header (emulator_plugin_pch)\n")
add_library(emulator_plugin_pch OBJECT "${CMAKE_CURRENT_BINARY_DIR}/plugin_pch.cpp")
target_include_directories(emulator_plugin_pch PRIVATE include "${EMULATOR_ROS_INCLUDE_DIR}" ${catkin_INCLUDE_DIRS}
  ${EIGEN3_INCLUDE_DIR})
target_precompile_headers(emulator_plugin_pch PRIVATE <ros/ros.h> "${EMULATOR_ROS_INCLUDE_DIR}/emulator/ros.hpp")
set_target_properties(emulator_plugin_pch PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_dependencies(emulator_plugin_pch ${catkin_EXPORTED_TARGETS})
add_library(emulator_ros SHARED src/ros/ros_bridge.cpp src/ros/master.cpp src/ros/master_watch.cpp src/ros/device_callbacks.cpp)
target_include_directories(emulator_ros PUBLIC include_ros src/ros)
target_link_libraries(emulator_ros PUBLIC emulator_core ${catkin_LIBRARIES})
add_dependencies(emulator_ros ${catkin_EXPORTED_TARGETS})
target_precompile_headers(emulator_ros REUSE_FROM emulator_plugin_pch)
add_executable(emulator_node src/ros/main.cpp src/ros/cli.cpp src/ros/device_list.cpp)
set_target_properties(emulator_node PROPERTIES OUTPUT_NAME emulator)
target_link_libraries(emulator_node emulator_ros emulator_python)

# --- device plugins: one folder per device family under plugins/ ------------------------------
# emulator_plugin(NAME n SOURCES a.cpp ... [LINK libs]): a MODULE library in the plugin folder.
function(emulator_plugin)
  cmake_parse_arguments(P "" "NAME" "SOURCES;LINK" ${ARGN})
  add_library(${P_NAME} MODULE ${P_SOURCES})
  target_link_libraries(${P_NAME} ${P_LINK} emulator_core ${catkin_LIBRARIES})
  target_include_directories(${P_NAME} PRIVATE "${EMULATOR_ROS_INCLUDE_DIR}" ${catkin_INCLUDE_DIRS})
  add_dependencies(${P_NAME} ${catkin_EXPORTED_TARGETS})
  target_precompile_headers(${P_NAME} REUSE_FROM emulator_plugin_pch)
  set_target_properties(${P_NAME} PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${EMULATOR_PLUGIN_DIR}")
  install(TARGETS ${P_NAME} LIBRARY DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}/plugins)  # beside the node
endfunction()
# emulator_plugin_logic(NAME n SOURCES ...): the ROS-free part of a plugin, for its unit tests.
function(emulator_plugin_logic)
  cmake_parse_arguments(P "" "NAME" "SOURCES" ${ARGN})
  add_library(${P_NAME} STATIC ${P_SOURCES})
  target_include_directories(${P_NAME} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${P_NAME} PUBLIC emulator_core)
  set_target_properties(${P_NAME} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
file(GLOB EMULATOR_PLUGIN_FOLDERS CONFIGURE_DEPENDS "${EMULATOR_REPO_ROOT}/plugins/*/CMakeLists.txt")
foreach(plugin_cmake ${EMULATOR_PLUGIN_FOLDERS})
  get_filename_component(plugin_dir "${plugin_cmake}" DIRECTORY)
  get_filename_component(plugin_name "${plugin_dir}" NAME)
  add_subdirectory("${plugin_dir}" "${CMAKE_CURRENT_BINARY_DIR}/plugins/${plugin_name}")
endforeach()

# --- the install space: `catkin_make install`, then source install/setup.bash ------------------
# The node finds its plugins beside itself (lib/emulator/plugins, as in the devel space), the
# Python devices in share/emulator_python_devices of the workspaces on CMAKE_PREFIX_PATH, and
# the `emulator` Python package through catkin_python_setup.
install(TARGETS emulator_core emulator_python emulator_ros
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION} ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(TARGETS emulator_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/emulator include_ros/emulator DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION})
install(DIRECTORY "${EMULATOR_REPO_ROOT}/python_devices/" DESTINATION share/emulator_python_devices
  PATTERN "__pycache__" EXCLUDE)
install(DIRECTORY "${EMULATOR_REPO_ROOT}/models" DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# --- tests and benchmarks (test/ at the repository root) ---------------------------------------
add_subdirectory("${EMULATOR_REPO_ROOT}/test" "${CMAKE_CURRENT_BINARY_DIR}/test")
