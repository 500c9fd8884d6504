pelletcell_test(NAME test_camera LABEL unit
  SOURCES test_camera_stream.cpp test_image_files.cpp test_replay_source.cpp
  LIBS hal_camera hal_llt_scanner core_config)
if(PELLETCELL_WITH_ARAVIS)
  target_compile_definitions(test_camera PRIVATE PELLETCELL_WITH_ARAVIS=1)  # which aravis case applies
  # Aravis's fake GigE Vision camera on 127.0.0.1 (GVCP port 3956: one at a time on the machine,
  # see tests/support/fake_gige_camera.h).
  pelletcell_test(NAME test_aravis_camera LABEL integration TIMEOUT 300
    SOURCES test_aravis_source.cpp
    LIBS hal_camera core_config PkgConfig::ARAVIS)
  set_tests_properties(test_aravis_camera PROPERTIES RESOURCE_LOCK fake_gige)
endif()
