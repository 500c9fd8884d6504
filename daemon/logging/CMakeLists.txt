# daemon_logging: spdlog to stderr / journald for pelletcelld.
add_library(daemon_logging STATIC logging.cpp)
pelletcell_module(daemon_logging)
target_link_libraries(daemon_logging PUBLIC core_common PRIVATE spdlog::spdlog)
