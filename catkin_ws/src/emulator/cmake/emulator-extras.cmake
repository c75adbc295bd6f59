# For packages of one's own that add device types (found with
# find_package(catkin REQUIRED COMPONENTS roscpp emulator)). See docs/adding_a_device.md.
#
# emulator_plugin(NAME n SOURCES a.cpp ... [LINK libs]): a native device plugin. It goes to
# <devel or install space>/lib/emulator_plugins, where the emulator looks in every workspace of
# CMAKE_PREFIX_PATH (as sourcing a workspace's setup.bash sets it). Not lib/emulator/: a folder of
# the emulator's name in the overlay would hide the emulator's own from rosrun.
function(emulator_plugin)
  cmake_parse_arguments(P "" "NAME" "SOURCES;LINK" ${ARGN})
  add_library(${P_NAME} MODULE ${P_SOURCES})
  target_include_directories(${P_NAME} PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(${P_NAME} ${P_LINK} ${catkin_LIBRARIES})
  if(catkin_EXPORTED_TARGETS)
    add_dependencies(${P_NAME} ${catkin_EXPORTED_TARGETS})
  endif()
  set_target_properties(${P_NAME} PROPERTIES CXX_STANDARD 17 LIBRARY_OUTPUT_DIRECTORY "${CATKIN_DEVEL_PREFIX}/lib/emulator_plugins")
  install(TARGETS ${P_NAME} LIBRARY DESTINATION lib/emulator_plugins)
endfunction()

# emulator_python_devices(dir ...): folders of Python device types (each a package whose
# __init__.py defines an emulator.Device). They are linked into
# <devel space>/share/emulator_python_devices (installed there too), where the emulator looks in
# every workspace of CMAKE_PREFIX_PATH.
function(emulator_python_devices)
  set(into "${CATKIN_DEVEL_PREFIX}/share/emulator_python_devices")
  file(MAKE_DIRECTORY "${into}")
  foreach(d ${ARGN})
    get_filename_component(abs "${d}" ABSOLUTE)
    get_filename_component(name "${abs}" NAME)
    file(CREATE_LINK "${abs}" "${into}/${name}" SYMBOLIC)
    install(DIRECTORY "${abs}" DESTINATION share/emulator_python_devices)
  endforeach()
endfunction()
