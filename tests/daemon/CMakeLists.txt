pelletcell_test(NAME test_daemon_operator LABEL unit
  SOURCES test_protocol.cpp test_operator_server.cpp test_notify.cpp
  LIBS daemon_operator daemon_notify daemon_logging nlohmann_json::nlohmann_json)
