find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
pelletcell_test(NAME test_demo_artifacts LABEL unit
  SOURCES test_report.cpp test_scan_image.cpp test_demo_config.cpp
          ${PROJECT_SOURCE_DIR}/tools/pelletctl/demo_config.cpp
  LIBS daemon_artifacts core_detection_common core_cloud core_config yaml-cpp ${OpenCV_LIBS}
       nlohmann_json::nlohmann_json)
target_include_directories(test_demo_artifacts SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
if(TARGET core_cell)
  target_sources(test_demo_artifacts PRIVATE test_artifact_observer.cpp)
endif()

# The must-show end-to-end run: the built pelletctl, pelletcell-sim and pelletcelld.
pelletcell_test(NAME test_demo_e2e LABEL integration TIMEOUT 600
  SOURCES test_demo_e2e.cpp
  LIBS nlohmann_json::nlohmann_json)
foreach(program pelletctl pelletcelld pelletcell-sim)
  if(TARGET ${program})
    add_dependencies(test_demo_e2e ${program})
  endif()
endforeach()

# pelletctl demo's refusals (no children started).
pelletcell_test(NAME test_demo_cli LABEL integration SOURCES test_demo_cli.cpp)
if(TARGET pelletctl)
  add_dependencies(test_demo_cli pelletctl)
endif()
# Alone: two real-time processes beside the other integration suites on a 2-core machine would
# measure the machine, not the cell.
set_tests_properties(test_demo_e2e PROPERTIES RUN_SERIAL TRUE)
