# core_calibration: calibration solvers (pure math on given poses and points, no I/O).
add_library(core_calibration STATIC sphere_hand_eye.cpp sphere_session_json.cpp)
pelletcell_module(core_calibration)
target_link_libraries(core_calibration PUBLIC core_geometry core_common Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json)
