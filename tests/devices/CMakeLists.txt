# tests/devices: the daemon's real devices against the simulated devices over real sockets.
pelletcell_test(NAME test_bin_sweep LABEL unit
  SOURCES test_bin_sweep.cpp
  LIBS core_motion core_config)
if(TARGET daemon_devices)
  pelletcell_test(NAME test_devices_rsi LABEL integration TIMEOUT 300
    SOURCES test_rsi_motion.cpp test_rsi_sessions.cpp test_rsi_pinning.cpp
    LIBS daemon_devices daemon_operator_devices sim_robot core_config nlohmann_json::nlohmann_json)
  # Own executable: it replaces the global operator new/delete.
  pelletcell_test(NAME test_devices_no_allocation LABEL integration TIMEOUT 120
    SOURCES test_no_allocation.cpp
    LIBS daemon_devices sim_robot core_config)
  if(TARGET sim_cell_server AND TARGET sim_scanner_stream)
    pelletcell_test(NAME test_devices_cell LABEL integration TIMEOUT 300
      SOURCES test_cell_devices.cpp
      LIBS daemon_devices sim_cell_server sim_world core_config)
  endif()
endif()
