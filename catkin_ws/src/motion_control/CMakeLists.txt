cmake_minimum_required(VERSION 3.16)
project(motion_control)
find_package(catkin REQUIRED COMPONENTS rospy actionlib_msgs geometry_msgs message_generation)

# The Python package (src/motion_control) goes on the devel space's PYTHONPATH.
catkin_python_setup()

add_action_files(FILES Move.action PickPlace.action)
generate_messages(DEPENDENCIES actionlib_msgs geometry_msgs)

catkin_package(CATKIN_DEPENDS rospy actionlib_msgs geometry_msgs message_runtime)

catkin_install_python(PROGRAMS scripts/motion_controller.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
