# The robot arm: its model, servos, controller, UDP format and RTDE server (no ROS, unit-tested)
# and the device.
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
emulator_plugin_logic(NAME robot_controller SOURCES arm_model.cpp joint_servo.cpp low_level_controller.cpp path_blend.cpp udp_protocol.cpp udp_socket.cpp
                      rtde_protocol.cpp rtde_server.cpp)
target_link_libraries(robot_controller PUBLIC PkgConfig::URDFDOM)
emulator_plugin(NAME robot SOURCES robot_device.cpp LINK robot_controller)
