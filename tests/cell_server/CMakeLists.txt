pelletcell_test(NAME test_cell_server_unit LABEL unit
  SOURCES test_fault_script.cpp test_sim_args.cpp test_cell_stepper.cpp
  LIBS sim_cell_server core_config nlohmann_json::nlohmann_json)
pelletcell_test(NAME test_cell_server LABEL integration TIMEOUT 120
  SOURCES test_scripted_pick.cpp
  LIBS sim_cell_server hal_kuka_rsi hal_gripper_io core_motion core_config nlohmann_json::nlohmann_json)
pelletcell_test(NAME test_sim_process LABEL integration TIMEOUT 120
  SOURCES test_sim_process.cpp
  LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_sim_process pelletcell-sim)
if(TARGET sim_scanner_stream AND TARGET hal_llt_scanner)
  pelletcell_test(NAME test_cell_scanner_stream LABEL integration TIMEOUT 120
    SOURCES test_scanner_stream.cpp
    LIBS sim_cell_server hal_llt_scanner hal_kuka_rsi core_motion core_config)
endif()
