# sim_camera: the simulated camera (pinhole ray-cast renderer of the cell world) and its TCP
# camera stream server (wire format of hal/camera). docs/camera.md.
add_library(sim_camera STATIC camera_renderer.cpp camera_stream_server.cpp)
pelletcell_module(sim_camera)
target_link_libraries(sim_camera PUBLIC hal_camera sim_scanner core_config core_geometry core_common Eigen3::Eigen
  PRIVATE hal_llt_scanner Threads::Threads)

