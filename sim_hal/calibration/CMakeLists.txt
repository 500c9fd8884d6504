# sim_calibration: simulated calibration targets and sessions (a sphere seen by the scanner model).
add_library(sim_calibration STATIC sphere_scan_sim.cpp sphere_session_sim.cpp tcp_session_sim.cpp
  camera_laser_sim.cpp camera_laser_session_sim.cpp)
pelletcell_module(sim_calibration)
target_link_libraries(sim_calibration PUBLIC sim_scanner core_calibration core_scan core_geometry
  core_config core_common Eigen3::Eigen)
# sim_calibration_camera: a checkerboard rendered by the simulated camera's pinhole model.
add_library(sim_calibration_camera STATIC checkerboard_render.cpp camera_session_sim.cpp
  board_hand_eye_sim.cpp)
pelletcell_module(sim_calibration_camera)
target_link_libraries(sim_calibration_camera PUBLIC sim_camera core_geometry core_common Eigen3::Eigen)
