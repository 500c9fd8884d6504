# Pick selection: pick points, feasibility, order and batch (see docs/detection.md).
add_library(core_picking STATIC pick_planner.cpp candidates.cpp faces.cpp contacts.cpp)
pelletcell_module(core_picking)
target_link_libraries(core_picking PUBLIC core_detection core_detection_common core_config core_geometry core_common)
