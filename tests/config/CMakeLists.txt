pelletcell_test(NAME test_config LABEL unit
  SOURCES test_sim_cell.cpp test_errors.cpp test_cross_field.cpp test_robustness.cpp
  test_field_coverage.cpp test_telegram_names.cpp test_camera.cpp test_scan_passes.cpp
  test_llt_keys.cpp test_check_all.cpp
  test_rsi_threads.cpp
  LIBS core_config)
if(TARGET pelletctl)
  # pelletctl check-config as a user runs it: exit codes and what it prints.
  pelletcell_test(NAME test_check_config_cli LABEL integration TIMEOUT 120
    SOURCES test_check_config_cli.cpp
    LIBS core_config)
  add_dependencies(test_check_config_cli pelletctl)
endif()
