# daemon_devices: cell::CellDevices over the real drivers (RSI motion, Modbus gripper, profile
# source, scan assembly). core_bin_sweep is pure planning (core/motion/bin_sweep.cpp); it is
# declared here because core/motion/CMakeLists.txt belongs to another module.
if(NOT TARGET core_bin_sweep)
  add_library(core_bin_sweep STATIC ${PROJECT_SOURCE_DIR}/core/motion/bin_sweep.cpp)
  pelletcell_module(core_bin_sweep)
  target_link_libraries(core_bin_sweep PUBLIC core_motion core_config core_geometry core_common)
endif()

if(TARGET hal_llt_scanner AND TARGET core_cell)
  add_library(daemon_devices STATIC rsi_motion.cpp gripper_link.cpp bin_scanner.cpp real_cell_devices.cpp)
  pelletcell_module(daemon_devices)
  target_link_libraries(daemon_devices
    PUBLIC core_cell core_bin_sweep core_scan core_motion core_config hal_kuka_rsi hal_gripper_io hal_llt_scanner
    PRIVATE spdlog::spdlog)
endif()
