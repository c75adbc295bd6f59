add_library(turntable MODULE turntable.cpp)
target_link_libraries(turntable emulator_core ${catkin_LIBRARIES})
add_dependencies(turntable ${catkin_EXPORTED_TARGETS})
set_target_properties(turntable PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${EMULATOR_PLUGIN_DIR}")
