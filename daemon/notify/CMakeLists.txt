# daemon_notify: systemd notify protocol (own implementation) and the watchdog pinger.
add_library(daemon_notify STATIC sd_notify.cpp watchdog.cpp)
pelletcell_module(daemon_notify)
target_link_libraries(daemon_notify PUBLIC Threads::Threads PRIVATE spdlog::spdlog)

# daemon_liveness: the controller's device calls timed for the watchdog.
if(TARGET core_cell)
  add_library(daemon_liveness STATIC watched_devices.cpp)
  pelletcell_module(daemon_liveness)
  target_link_libraries(daemon_liveness PUBLIC core_cell)
endif()
