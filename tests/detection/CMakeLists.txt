pelletcell_test(NAME test_detection LABEL unit
  SOURCES test_common.cpp test_model_detector.cpp test_scan_view.cpp
  LIBS core_detection_model core_detection_common core_detection)
# Runs the built pelletctl: the `detect` command-line contract.
pelletcell_test(NAME test_detect_cli LABEL integration
  SOURCES test_detect_cli.cpp
  LIBS core_detection_common core_cloud)
if(TARGET pelletctl)
  add_dependencies(test_detect_cli pelletctl)
endif()
# The model on clouds from the simulator's scanner model, sweep and scan assembly.
pelletcell_test(NAME test_detection_sim LABEL unit
  SOURCES test_model_sim_scan.cpp test_end_to_end_pairs.cpp
  LIBS core_detection_model core_detection_common core_detection core_config core_scan sim_scan)
