# core_calibration: calibration solvers (pure math on given poses and points, no I/O).
add_library(core_calibration STATIC sphere_hand_eye.cpp)
pelletcell_module(core_calibration)
target_link_libraries(core_calibration PUBLIC core_geometry core_common Eigen3::Eigen)
