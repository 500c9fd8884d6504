pelletcell_test(NAME test_daemon_operator LABEL unit
  SOURCES test_protocol.cpp test_operator_server.cpp test_notify.cpp
  LIBS daemon_operator daemon_notify daemon_logging nlohmann_json::nlohmann_json)
# pelletctl's operator output (its sources are compiled in; pelletctl is an executable).
pelletcell_test(NAME test_pelletctl_operator LABEL unit
  SOURCES test_operator_format.cpp ${PROJECT_SOURCE_DIR}/tools/pelletctl/operator_format.cpp
  LIBS nlohmann_json::nlohmann_json)

# The process tests run the built pelletcelld and pelletctl.
if(TARGET pelletcelld)
  pelletcell_test(NAME test_daemon_process LABEL integration TIMEOUT 180
    SOURCES test_daemon_process.cpp
    LIBS daemon_operator nlohmann_json::nlohmann_json)
  add_dependencies(test_daemon_process pelletcelld pelletctl)
endif()
