# A device plugin: a MODULE library in the emulator's plugin directory.
add_library(presence_sensor MODULE presence_sensor.cpp)
target_link_libraries(presence_sensor emulator_core ${catkin_LIBRARIES})
add_dependencies(presence_sensor ${catkin_EXPORTED_TARGETS})
set_target_properties(presence_sensor PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${EMULATOR_PLUGIN_DIR}")
