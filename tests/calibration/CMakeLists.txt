pelletcell_test(NAME test_calibration LABEL unit
  SOURCES test_sphere_solver.cpp test_sphere_sim.cpp test_sphere_sim_calibration.cpp
    test_sphere_session_json.cpp test_tcp_pivot.cpp test_camera_laser.cpp test_camera_laser_session.cpp
    test_board_hand_eye.cpp
  LIBS core_calibration sim_calibration sim_calibration_camera)
# Runs the built pelletctl: the calibrate-scanner command-line contract.
pelletcell_test(NAME test_calibrate_cli LABEL integration
  SOURCES test_calibrate_cli.cpp
  LIBS core_calibration core_geometry yaml-cpp nlohmann_json::nlohmann_json)
if(TARGET pelletctl)
  add_dependencies(test_calibrate_cli pelletctl)
endif()
# Camera intrinsics and pose from rendered checkerboards (OpenCV inside core_calibration_camera).
pelletcell_test(NAME test_camera_calibration LABEL unit
  SOURCES test_camera_calibration.cpp test_camera_session_json.cpp
  LIBS core_calibration_camera sim_calibration_camera)
# Runs the built pelletctl: the calibrate-camera command-line contract on simulated sessions.
pelletcell_test(NAME test_calibrate_camera_cli LABEL integration
  SOURCES test_calibrate_camera_cli.cpp
  LIBS core_calibration_camera core_geometry yaml-cpp nlohmann_json::nlohmann_json)
if(TARGET pelletctl)
  add_dependencies(test_calibrate_camera_cli pelletctl)
endif()
# Runs the built pelletctl: the calibrate-tcp command-line contract on simulated pivot sessions.
pelletcell_test(NAME test_calibrate_tcp_cli LABEL integration
  SOURCES test_calibrate_tcp_cli.cpp
  LIBS core_calibration core_geometry yaml-cpp nlohmann_json::nlohmann_json)
if(TARGET pelletctl)
  add_dependencies(test_calibrate_tcp_cli pelletctl)
endif()
# Runs the built pelletctl: the calibrate-camera-laser command-line contract on simulated sessions.
pelletcell_test(NAME test_calibrate_camera_laser_cli LABEL integration
  SOURCES test_calibrate_camera_laser_cli.cpp
  LIBS core_calibration core_geometry yaml-cpp nlohmann_json::nlohmann_json)
if(TARGET pelletctl)
  add_dependencies(test_calibrate_camera_laser_cli pelletctl)
endif()
