# sim_scanner_stream: ProfileStreamServer, the simulated scanner's TCP profile stream.
add_library(sim_scanner_stream STATIC profile_stream_server.cpp)
pelletcell_module(sim_scanner_stream)
target_link_libraries(sim_scanner_stream PUBLIC hal_llt_scanner core_scan core_common Threads::Threads)
