# Scanner-to-flange sphere calibration: recovered mount error vs poses, noise and robot error.
add_executable(sphere_calibration_bench sphere_calibration_bench.cpp)
target_link_libraries(sphere_calibration_bench PRIVATE sim_calibration core_calibration pelletcell_warnings)
