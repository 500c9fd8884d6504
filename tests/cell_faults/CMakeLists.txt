# The daemon's end-to-end fault tests (issue 6) against the built pelletcelld and pelletcell-sim,
# and unit tests of the fixes they led to.
if(NOT TARGET daemon_operator OR NOT TARGET core_config)
  return()
endif()

# The harness: the two processes started the way pelletctl demo does (its ChildProcess and
# config copy), the operator client, truth.json.
add_library(cell_faults_harness STATIC cell_run.cpp
  ${PROJECT_SOURCE_DIR}/tools/pelletctl/demo_process.cpp ${PROJECT_SOURCE_DIR}/tools/pelletctl/demo_config.cpp)
pelletcell_module(cell_faults_harness)
target_compile_definitions(cell_faults_harness PRIVATE
  PELLETCELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PELLETCELL_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(cell_faults_harness PUBLIC daemon_operator core_config core_common nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp Threads::Threads)

foreach(fault modbus_down vacuum_lost rsi_silence daemon_killed)
  pelletcell_test(NAME test_fault_${fault} LABEL integration TIMEOUT 400
    SOURCES test_fault_${fault}.cpp LIBS cell_faults_harness)
  foreach(program pelletctl pelletcelld pelletcell-sim)
    if(TARGET ${program})
      add_dependencies(test_fault_${fault} ${program})
    endif()
  endforeach()
  # Alone: two real-time processes beside other suites on a 2-core machine measure the machine.
  set_tests_properties(test_fault_${fault} PROPERTIES RUN_SERIAL TRUE)
endforeach()

# The fixes' own tests: the gripper link riding out an outage (simulated coupler on loopback,
# hence integration, a few seconds) and the controller meeting a dark gripper reading (virtual time).
if(TARGET daemon_devices AND TARGET sim_modbus)
  pelletcell_test(NAME test_gripper_link_outage LABEL integration TIMEOUT 120
    SOURCES test_gripper_link_outage.cpp LIBS daemon_devices sim_modbus hal_gripper_io)
endif()
if(TARGET core_cell AND TARGET sim_cell AND TARGET sim_scan)
  pelletcell_test(NAME test_link_drop_controller LABEL unit
    SOURCES test_link_drop_controller.cpp ${PROJECT_SOURCE_DIR}/tests/cell/world_devices.cpp
    LIBS core_cell daemon_state sim_cell sim_scan sim_world core_config nlohmann_json::nlohmann_json)
endif()
