# core_calibration: calibration solvers (pure math on given poses and points, no I/O).
add_library(core_calibration STATIC sphere_hand_eye.cpp sphere_session_json.cpp tcp_pivot.cpp
  tcp_session_json.cpp session_json_util.cpp camera_laser.cpp camera_laser_session_json.cpp
  board_hand_eye.cpp)
pelletcell_module(core_calibration)
target_link_libraries(core_calibration PUBLIC core_geometry core_common Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json)
# core_calibration_camera: checkerboard corners and camera calibration; OpenCV stays in its one .cpp.
find_package(OpenCV REQUIRED COMPONENTS core calib3d)
add_library(core_calibration_camera STATIC camera_calibration.cpp camera_session_json.cpp)
pelletcell_module(core_calibration_camera)
target_link_libraries(core_calibration_camera PUBLIC core_calibration core_geometry core_common
  Eigen3::Eigen PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(core_calibration_camera SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
