pelletcell_test(NAME test_camera LABEL unit
  SOURCES test_camera_stream.cpp test_image_files.cpp test_replay_source.cpp
  LIBS hal_camera hal_llt_scanner core_config)
