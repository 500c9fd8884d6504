find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
pelletcell_test(NAME test_demo_artifacts LABEL unit
  SOURCES test_report.cpp test_scan_image.cpp
  LIBS daemon_artifacts core_detection_common core_cloud ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(test_demo_artifacts SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
if(TARGET core_cell)
  target_sources(test_demo_artifacts PRIVATE test_artifact_observer.cpp)
endif()
