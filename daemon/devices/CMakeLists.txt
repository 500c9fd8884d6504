# daemon_devices: cell::CellDevices over the real drivers (RSI motion, Modbus gripper, profile
# source, scan assembly). The sweep planning itself is pure and lives in core_motion.

if(TARGET hal_llt_scanner AND TARGET core_cell)
  add_library(daemon_devices STATIC rsi_motion.cpp gripper_link.cpp bin_scanner.cpp real_cell_devices.cpp
    camera_link.cpp)
  pelletcell_module(daemon_devices)
  target_link_libraries(daemon_devices
    PUBLIC core_cell core_scan core_motion core_config hal_kuka_rsi hal_gripper_io hal_llt_scanner hal_camera
    PRIVATE spdlog::spdlog)
endif()
