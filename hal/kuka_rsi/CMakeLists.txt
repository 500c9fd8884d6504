# hal_kuka_rsi: RSI telegram codec, controller-config generator, the real-time link, pose history.
add_library(hal_kuka_rsi STATIC
  rsi_telegram.cpp pose_history.cpp rsi_driver.cpp rsi_thread.cpp rsi_standby.cpp rsi_monitor.cpp rsi_controller_config.cpp
  rsi_move.cpp)
pelletcell_module(hal_kuka_rsi)
target_link_libraries(hal_kuka_rsi PUBLIC core_motion core_geometry core_config core_common Threads::Threads
  PRIVATE spdlog::spdlog)
add_subdirectory(fuzz)
