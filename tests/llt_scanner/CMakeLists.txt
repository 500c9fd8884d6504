pelletcell_test(NAME test_llt_scanner LABEL unit
  SOURCES test_wire_format.cpp test_recording.cpp test_llt_buffer.cpp test_llt_corpus.cpp test_llt_settings.cpp
  LIBS hal_llt_scanner)
if(TARGET sim_scanner_stream)
  pelletcell_test(NAME test_profile_stream LABEL integration TIMEOUT 120
    SOURCES test_stream_loopback.cpp test_stream_faults.cpp
    LIBS hal_llt_scanner sim_scanner_stream)
endif()
if(TARGET sim_scanner_stream AND TARGET pelletctl)
  pelletcell_test(NAME test_scan_record_cli LABEL integration TIMEOUT 120
    SOURCES test_scan_record_cli.cpp
    LIBS hal_llt_scanner sim_scanner_stream nlohmann_json::nlohmann_json)
  add_dependencies(test_scan_record_cli pelletctl)
endif()
if(PELLETCELL_WITH_ARAVIS)
  # The llt driver against Aravis's fake GigE Vision camera on 127.0.0.1 (GVCP port 3956: one at
  # a time on the machine, see tests/support/fake_gige_camera.h).
  pelletcell_test(NAME test_llt_aravis LABEL integration TIMEOUT 300
    SOURCES test_llt_aravis.cpp test_llt_config_path.cpp
    LIBS hal_llt_scanner PkgConfig::ARAVIS)
  set_tests_properties(test_llt_aravis PROPERTIES RESOURCE_LOCK fake_gige)
  if(TARGET daemon_devices)
    # test_llt_config_path: the daemon's device factory too.
    target_link_libraries(test_llt_aravis PRIVATE daemon_devices)
    target_compile_definitions(test_llt_aravis PRIVATE PELLETCELL_TEST_DEVICES)
  endif()
endif()
