# daemon_operator: the operator socket server and client (JSON lines, peer check, events).
add_library(daemon_operator STATIC
  request.cpp line_framer.cpp peer_policy.cpp listen_socket.cpp operator_server.cpp operator_client.cpp)
pelletcell_module(daemon_operator)
target_link_libraries(daemon_operator PUBLIC core_common Threads::Threads
  PRIVATE spdlog::spdlog nlohmann_json::nlohmann_json)
