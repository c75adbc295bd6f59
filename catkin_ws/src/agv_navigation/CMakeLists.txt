cmake_minimum_required(VERSION 3.16)
project(agv_navigation)
set(CMAKE_CXX_STANDARD 17)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
find_package(catkin REQUIRED COMPONENTS roscpp rospy nav_msgs geometry_msgs emulator_msgs)
find_package(ompl REQUIRED)
find_package(Eigen3 REQUIRED)
catkin_python_setup()  # agv_navigation.steering
catkin_package(CATKIN_DEPENDS roscpp rospy nav_msgs geometry_msgs emulator_msgs)
include_directories(src ${catkin_INCLUDE_DIRS} ${OMPL_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIR})

# The planning itself, without ROS (unit-tested).
add_library(agv_planning STATIC src/floor_grid.cpp src/planner.cpp)
target_link_libraries(agv_planning ${OMPL_LIBRARIES})
set_target_properties(agv_planning PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(planner src/planner_node.cpp)
target_link_libraries(planner agv_planning ${catkin_LIBRARIES})
add_dependencies(planner ${catkin_EXPORTED_TARGETS})
install(TARGETS planner RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

catkin_install_python(PROGRAMS scripts/path_follower.py scripts/traffic_manager.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(agv_planning_tests test/test_planning.cpp)
  target_link_libraries(agv_planning_tests agv_planning gtest_main)
endif()

add_executable(bench_planner bench/bench_planner.cpp)
target_link_libraries(bench_planner agv_planning)
