# The power-and-free conveyor: the line logic (no ROS, unit-tested) and the device plugin.
add_library(pnf_line STATIC track.cpp line.cpp)
target_include_directories(pnf_line PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pnf_line PUBLIC emulator_core)
set_target_properties(pnf_line PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(conveyor MODULE devices.cpp)
target_link_libraries(conveyor pnf_line emulator_core ${catkin_LIBRARIES})
add_dependencies(conveyor ${catkin_EXPORTED_TARGETS})
set_target_properties(conveyor PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${EMULATOR_PLUGIN_DIR}")
