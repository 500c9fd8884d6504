pelletcell_test(NAME test_cell LABEL unit
  SOURCES test_journal.cpp test_geometry.cpp test_file_store.cpp test_cycle.cpp test_faults.cpp test_restart.cpp
    test_scan_views.cpp test_turned_pick.cpp test_empty_proof.cpp test_tube_jam.cpp world_devices.cpp
  LIBS core_cell daemon_state sim_cell sim_scan sim_world core_config nlohmann_json::nlohmann_json)
pelletcell_test(NAME test_cell_bins LABEL integration
  SOURCES test_bins.cpp test_bins_empty.cpp test_bins_why.cpp world_devices.cpp
  LIBS core_cell sim_cell sim_scan sim_world core_config nlohmann_json::nlohmann_json)
