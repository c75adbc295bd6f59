# Tests in layers (see test/README.md): unit (no roscore), integration (a world stepped headless),
# rostest scenarios (the real ROS graph). Benchmarks live in test/bench and are never timed tests.
set(EMULATOR_TEST_DEFS
  EMULATOR_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  EMULATOR_MODELS_DIR="${EMULATOR_REPO_ROOT}/models"
  EMULATOR_PLUGIN_BUILD_DIR="${EMULATOR_PLUGIN_DIR}")

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)

  file(GLOB unit_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.cpp")
  catkin_add_gtest(emulator_unit_tests ${unit_sources})
  target_link_libraries(emulator_unit_tests emulator_core gtest_main)
  target_compile_definitions(emulator_unit_tests PRIVATE ${EMULATOR_TEST_DEFS})

  file(GLOB conveyor_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/unit/conveyor/test_*.cpp")
  catkin_add_gtest(conveyor_unit_tests ${conveyor_sources})
  target_link_libraries(conveyor_unit_tests pnf_line gtest_main)

  file(GLOB agv_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/unit/agv/test_*.cpp")
  catkin_add_gtest(agv_unit_tests ${agv_sources})
  target_link_libraries(agv_unit_tests agv_drive gtest_main)

  file(GLOB robot_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/unit/robot/test_*.cpp")
  catkin_add_gtest(robot_unit_tests ${robot_sources})
  target_link_libraries(robot_unit_tests robot_controller gtest_main)
  target_compile_definitions(robot_unit_tests PRIVATE ${EMULATOR_TEST_DEFS})

  file(GLOB floor_map_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/unit/floor_map/test_*.cpp")
  catkin_add_gtest(floor_map_unit_tests ${floor_map_sources})
  target_link_libraries(floor_map_unit_tests floor_raster gtest_main)

  file(GLOB feeder_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/unit/feeder/test_*.cpp")
  catkin_add_gtest(feeder_unit_tests ${feeder_sources})
  target_link_libraries(feeder_unit_tests feeder_vibration gtest_main)

  file(GLOB modbus_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/unit/modbus/test_*.cpp")
  catkin_add_gtest(modbus_unit_tests ${modbus_sources})
  target_link_libraries(modbus_unit_tests modbus_point_map gtest_main)

  file(GLOB laser_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/unit/laser/test_*.cpp")
  catkin_add_gtest(laser_unit_tests ${laser_sources})
  target_link_libraries(laser_unit_tests laser_sweep gtest_main)

  file(GLOB tracker_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/unit/agv_tracker/test_*.cpp")
  catkin_add_gtest(agv_tracker_unit_tests ${tracker_sources})
  target_link_libraries(agv_tracker_unit_tests agv_sighting gtest_main)

  file(GLOB integration_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/integration/test_*.cpp")
  catkin_add_gtest(emulator_integration_tests ${integration_sources})
  target_link_libraries(emulator_integration_tests emulator_core emulator_python robot_controller gtest_main)
  target_compile_definitions(emulator_integration_tests PRIVATE ${EMULATOR_TEST_DEFS})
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
endif()

add_subdirectory(bench)
