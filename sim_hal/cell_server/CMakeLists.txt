# sim_cell_server: the simulated cell process as a library (world stepping, robot loop program,
# Modbus and scanner servers, faults, truth) and the pelletcell-sim executable.
add_library(sim_cell_server STATIC fault_script.cpp cell_stepper.cpp cell_server.cpp world_threads.cpp supervisor.cpp
  sim_args.cpp)
pelletcell_module(sim_cell_server)
target_link_libraries(sim_cell_server PUBLIC sim_cell sim_robot hal_kuka_rsi sim_modbus sim_scanner sim_world core_config
  core_geometry core_common Threads::Threads
  PRIVATE sim_camera spdlog::spdlog nlohmann_json::nlohmann_json)
if(TARGET sim_scanner_stream)
  target_sources(sim_cell_server PRIVATE profile_publisher_stream.cpp)
  target_link_libraries(sim_cell_server PRIVATE sim_scanner_stream)
else()
  target_sources(sim_cell_server PRIVATE profile_publisher_none.cpp)
endif()

add_executable(pelletcell-sim main.cpp)
pelletcell_module(pelletcell-sim)
target_link_libraries(pelletcell-sim PRIVATE sim_cell_server sim_world core_config spdlog::spdlog)
