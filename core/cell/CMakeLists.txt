# core_cell: the cell controller state machine and the pick journal model (no I/O, no clock).
add_library(core_cell STATIC journal.cpp cell_geometry.cpp open_step.cpp cell_controller.cpp pick_sequence.cpp
            scan_cycle.cpp empty_proof.cpp scan_views.cpp turned_pick.cpp recovery.cpp)
pelletcell_module(core_cell)
target_link_libraries(core_cell PUBLIC core_motion core_picking core_detection core_scan core_cloud core_config core_geometry core_common
  PRIVATE nlohmann_json::nlohmann_json)
