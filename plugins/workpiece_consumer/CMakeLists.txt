add_library(workpiece_consumer MODULE workpiece_consumer.cpp)
target_link_libraries(workpiece_consumer emulator_core ${catkin_LIBRARIES})
add_dependencies(workpiece_consumer ${catkin_EXPORTED_TARGETS})
set_target_properties(workpiece_consumer PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${EMULATOR_PLUGIN_DIR}")
