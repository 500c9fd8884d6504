# daemon_notify: systemd notify protocol (own implementation) and the watchdog pinger.
add_library(daemon_notify STATIC sd_notify.cpp watchdog.cpp)
pelletcell_module(daemon_notify)
target_link_libraries(daemon_notify PUBLIC Threads::Threads PRIVATE spdlog::spdlog)
