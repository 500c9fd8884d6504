# daemon_operator: the operator socket server and client (JSON lines, peer check, events).
add_library(daemon_operator STATIC
  request.cpp line_framer.cpp peer_policy.cpp listen_socket.cpp operator_server.cpp operator_client.cpp)
pelletcell_module(daemon_operator)
target_link_libraries(daemon_operator PUBLIC core_common Threads::Threads
  PRIVATE spdlog::spdlog nlohmann_json::nlohmann_json)

# daemon_operator_cell: the socket's backend over the cell controller, and the event observer.
if(TARGET core_cell)
  add_library(daemon_operator_cell STATIC cell_backend.cpp cell_events.cpp)
  pelletcell_module(daemon_operator_cell)
  target_link_libraries(daemon_operator_cell PUBLIC daemon_operator daemon_notify core_cell
    PRIVATE daemon_logging spdlog::spdlog nlohmann_json::nlohmann_json)
endif()

# daemon_operator_devices: the real devices' status for `status`.
if(TARGET daemon_devices)
  add_library(daemon_operator_devices STATIC devices_json.cpp)
  pelletcell_module(daemon_operator_devices)
  target_link_libraries(daemon_operator_devices PUBLIC daemon_devices PRIVATE nlohmann_json::nlohmann_json)
endif()
