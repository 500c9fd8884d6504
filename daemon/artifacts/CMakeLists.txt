# Run artifacts: the report (pure), the scan picture (OpenCV, in scan_image.cpp only), the per-scan
# files (with the camera's picture, hal_camera) and event log, and the CellObserver that writes them
# once core/cell has landed.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(daemon_artifacts STATIC report.cpp scan_image.cpp scan_files.cpp)
pelletcell_module(daemon_artifacts)
target_link_libraries(daemon_artifacts PUBLIC core_cloud core_config core_detection core_picking core_common hal_camera
  nlohmann_json::nlohmann_json Threads::Threads spdlog::spdlog)
target_link_libraries(daemon_artifacts PRIVATE ${OpenCV_LIBS})
target_include_directories(daemon_artifacts SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
if(TARGET core_cell)
  target_sources(daemon_artifacts PRIVATE artifact_observer.cpp)
  target_link_libraries(daemon_artifacts PUBLIC core_cell)
endif()
