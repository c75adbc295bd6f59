# Tests in layers (see test/README.md): unit (no roscore), integration (a world stepped headless),
# rostest scenarios (the real ROS graph). Benchmarks live in test/bench and are never timed tests.
set(EMULATOR_TEST_DEFS
  EMULATOR_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  EMULATOR_MODELS_DIR="${EMULATOR_REPO_ROOT}/models"
  EMULATOR_PLUGIN_BUILD_DIR="${EMULATOR_PLUGIN_DIR}")

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)

  # emulator_gtest(NAME n FOLDER f LINK libs... [DEFS]): the gtest executable of the test_*.cpp in
  # f, compiled in unity batches like the rest (the package's CMakeLists says why): a test file's
  # helpers need names no other test file of its folder uses.
  function(emulator_gtest)
    cmake_parse_arguments(G "DEFS" "NAME;FOLDER" "LINK" ${ARGN})
    file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${G_FOLDER}/test_*.cpp")
    catkin_add_gtest(${G_NAME} ${sources})
    target_link_libraries(${G_NAME} ${G_LINK} gtest_main)
    if(G_DEFS)
      target_compile_definitions(${G_NAME} PRIVATE ${EMULATOR_TEST_DEFS})
    endif()
  endfunction()
  emulator_gtest(NAME emulator_unit_tests FOLDER unit LINK emulator_core DEFS)
  emulator_gtest(NAME conveyor_unit_tests FOLDER unit/conveyor LINK pnf_line)
  emulator_gtest(NAME agv_unit_tests FOLDER unit/agv LINK agv_drive)
  emulator_gtest(NAME robot_unit_tests FOLDER unit/robot LINK robot_controller DEFS)
  emulator_gtest(NAME floor_map_unit_tests FOLDER unit/floor_map LINK floor_raster)
  emulator_gtest(NAME feeder_unit_tests FOLDER unit/feeder LINK feeder_vibration)
  emulator_gtest(NAME modbus_unit_tests FOLDER unit/modbus LINK modbus_point_map)
  emulator_gtest(NAME laser_unit_tests FOLDER unit/laser LINK laser_sweep)
  emulator_gtest(NAME agv_tracker_unit_tests FOLDER unit/agv_tracker LINK agv_sighting)
  emulator_gtest(NAME emulator_integration_tests FOLDER integration LINK emulator_core emulator_python robot_controller DEFS)
  add_dependencies(emulator_integration_tests presence_sensor robot feeder plant_camera conveyor agv turntable workpiece_consumer floor_map
    laser_scanner
    agv_tracker
    modbus_server)

  # rostest nodes are found by roslaunch in the package's devel lib folder.
  # Symbolic links, so that an edited test runs without a reconfigure.
  file(GLOB rostest_nodes CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/rostest/*.py")
  file(MAKE_DIRECTORY "${CATKIN_DEVEL_PREFIX}/lib/emulator")
  foreach(node ${rostest_nodes})
    get_filename_component(node_name "${node}" NAME)
    file(CREATE_LINK "${node}" "${CATKIN_DEVEL_PREFIX}/lib/emulator/${node_name}" SYMBOLIC)
  endforeach()
  file(GLOB rostest_files CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/rostest/*.test")
  foreach(t ${rostest_files})
    add_rostest(${t} DEPENDENCIES emulator_node presence_sensor)
  endforeach()
  # the scenario-test example of docs/testing_with_the_emulator.md, a user's test outside our scenes
  set(example_test "${CMAKE_CURRENT_SOURCE_DIR}/../examples/scenario_test")
  file(CREATE_LINK "${example_test}/test_line.py" "${CATKIN_DEVEL_PREFIX}/lib/emulator/test_line.py" SYMBOLIC)
  add_rostest("${example_test}/line.test" DEPENDENCIES emulator_node conveyor)
  # `catkin_make run_tests -j2` runs two scenarios at a time (each rostest has a master of its
  # own). These bind the demonstrator's and the robot cell's fixed robot ports (UDP 50101 on),
  # so they take turns: each waits for the one before it.
  set(previous "")
  foreach(name demonstrator demonstrator_faults runtime_fuzz_demonstrator robot)
    string(REPLACE "/" "_" target "_run_tests_emulator_rostest_${CMAKE_CURRENT_SOURCE_DIR}/rostest/${name}.test")
    if(previous)
      add_dependencies(${target} ${previous})
    endif()
    set(previous ${target})
  endforeach()
endif()

add_subdirectory(bench)
