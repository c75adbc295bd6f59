# The AGV: the drive logic (no ROS, unit-tested) and the device plugin.
add_library(agv_drive STATIC drive.cpp)
target_include_directories(agv_drive PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(agv_drive PUBLIC emulator_core)
set_target_properties(agv_drive PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(agv MODULE agv_device.cpp)
target_link_libraries(agv agv_drive emulator_core ${catkin_LIBRARIES})
add_dependencies(agv ${catkin_EXPORTED_TARGETS})
set_target_properties(agv PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${EMULATOR_PLUGIN_DIR}")
