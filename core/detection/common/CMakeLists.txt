# Helpers shared by the detection methods (model, and whoever else wants them).
add_library(core_detection_common STATIC
  usable_points.cpp height_grid.cpp surface_normals.cpp regions.cpp exposure.cpp synthetic_pile.cpp
  scan_view.cpp)
pelletcell_module(core_detection_common)
target_link_libraries(core_detection_common PUBLIC core_cloud core_config core_geometry core_common Eigen3::Eigen)
