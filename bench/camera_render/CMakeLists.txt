# The simulated camera's render time (tile culling vs the plain reference) and GRAB over loopback.
add_executable(bench_camera_render bench_camera_render.cpp)
pelletcell_module(bench_camera_render)
target_link_libraries(bench_camera_render PRIVATE sim_camera hal_camera core_config)
