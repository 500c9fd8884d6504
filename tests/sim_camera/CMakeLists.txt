pelletcell_test(NAME test_sim_camera LABEL unit
  SOURCES test_renderer.cpp
  LIBS sim_camera core_config core_geometry)
pelletcell_test(NAME test_camera_stream LABEL integration TIMEOUT 120
  SOURCES test_camera_loopback.cpp
  LIBS sim_camera hal_camera core_config Threads::Threads)
