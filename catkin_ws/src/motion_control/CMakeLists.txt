cmake_minimum_required(VERSION 3.16)
project(motion_control)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Each extension's sources compiled as one unity batch: they share Eigen's and pybind11's headers,
# most of their compile time (see the emulator package's CMakeLists; EMULATOR_UNITY_BUILD=OFF
# turns it off for both packages).
option(EMULATOR_UNITY_BUILD "compile each target's sources in unity batches" ON)
set(CMAKE_UNITY_BUILD ${EMULATOR_UNITY_BUILD})

find_package(catkin REQUIRED COMPONENTS rospy actionlib_msgs geometry_msgs message_generation)
# Debian's ROS Python is /usr/bin/python3; the extension must be built for that interpreter.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
find_package(pybind11 REQUIRED)
find_package(Eigen3 REQUIRED)

# The Python package (src/motion_control) goes on the devel space's PYTHONPATH.
catkin_python_setup()

add_action_files(FILES Move.action PickPlace.action)
generate_messages(DEPENDENCIES actionlib_msgs geometry_msgs)

catkin_package(CATKIN_DEPENDS rospy actionlib_msgs geometry_msgs message_runtime)

# motion_control._kinematics_core: the control cycle's and the planner's kinematics compiled
# (src/kinematics_core); the Python reference in src/motion_control/kinematics.py is its oracle.
pybind11_add_module(_kinematics_core
  src/kinematics_core/bindings.cpp src/kinematics_core/chain.cpp src/kinematics_core/pose.cpp
  src/kinematics_core/solvers.cpp)
target_compile_options(_kinematics_core PRIVATE -Wall -Wextra)
target_link_libraries(_kinematics_core PRIVATE Eigen3::Eigen)
# Next to the devel space's motion_control/__init__.py, whose package path also covers src/.
set_target_properties(_kinematics_core PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_PYTHON_DESTINATION})
install(TARGETS _kinematics_core LIBRARY DESTINATION ${CATKIN_PACKAGE_PYTHON_DESTINATION})

# motion_control._link_core: the UDP links to all robots through one socket (src/link_core), with
# the robot's own packet codec compiled in (plugins/robot/udp_protocol.cpp: one codec for both
# ends of the wire); the Python reference is src/motion_control/robot_links.py.
set(ROBOT_PROTOCOL_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../../../plugins/robot)
pybind11_add_module(_link_core
  src/link_core/bindings.cpp src/link_core/robot_links.cpp ${ROBOT_PROTOCOL_DIR}/udp_protocol.cpp)
target_include_directories(_link_core PRIVATE ${ROBOT_PROTOCOL_DIR})
target_compile_options(_link_core PRIVATE -Wall -Wextra)
set_target_properties(_link_core PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_PYTHON_DESTINATION})
install(TARGETS _link_core LIBRARY DESTINATION ${CATKIN_PACKAGE_PYTHON_DESTINATION})

catkin_install_python(PROGRAMS scripts/motion_controller.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
