# Scanner-to-flange sphere calibration: recovered mount error vs poses, noise and robot error.
add_executable(sphere_calibration_bench sphere_calibration_bench.cpp)
target_link_libraries(sphere_calibration_bench PRIVATE sim_calibration core_calibration pelletcell_warnings)
# Camera intrinsics and T_base_camera from rendered checkerboards vs views, image noise, board pose error.
add_executable(camera_calibration_bench camera_calibration_bench.cpp)
target_link_libraries(camera_calibration_bench PRIVATE sim_calibration_camera core_calibration_camera
  pelletcell_warnings)
# TCP by the pivot method vs poses, tilt, touch and robot pose error.
add_executable(tcp_calibration_bench tcp_calibration_bench.cpp)
target_link_libraries(tcp_calibration_bench PRIVATE sim_calibration core_calibration pelletcell_warnings)
# Camera to laser (Zhang & Pless) vs views, range noise and the camera's plane error.
add_executable(camera_laser_bench camera_laser_bench.cpp)
target_link_libraries(camera_laser_bench PRIVATE sim_calibration core_calibration pelletcell_warnings)
# Board-on-flange hand-eye (AX = ZB): T_base_camera and T_flange_board vs views, tilt, camera and robot error.
add_executable(board_hand_eye_bench board_hand_eye_bench.cpp)
target_link_libraries(board_hand_eye_bench PRIVATE sim_calibration_camera core_calibration pelletcell_warnings)
