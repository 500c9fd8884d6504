pelletcell_test(NAME test_sim_camera LABEL unit
  SOURCES test_renderer.cpp
  LIBS sim_camera core_config core_geometry)
pelletcell_test(NAME test_camera_stream LABEL integration TIMEOUT 120
  SOURCES test_camera_loopback.cpp
  LIBS sim_camera hal_camera core_config Threads::Threads)
if(TARGET pelletcell-sim AND TARGET pelletctl)
  pelletcell_test(NAME test_sim_camera_process LABEL integration TIMEOUT 180
    SOURCES test_sim_camera_process.cpp
    LIBS hal_camera core_config nlohmann_json::nlohmann_json)
  add_dependencies(test_sim_camera_process pelletcell-sim pelletctl)
endif()
