# pelletctl: one executable; each cmd_*.cpp registers one subcommand and owns its logic.
file(GLOB pelletctl_commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/operator_*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/demo_*.cpp)
add_library(pelletctl_args STATIC args.cpp)
pelletcell_module(pelletctl_args)
add_executable(pelletctl main.cpp calibrate_common.cpp ${pelletctl_commands})
pelletcell_module(pelletctl)
target_link_libraries(pelletctl PRIVATE pelletctl_args spdlog::spdlog core_common)
# Link every module that exists; a command uses what it needs.
foreach(lib core_geometry core_config core_cloud core_scan core_detection core_picking
            core_motion core_calibration core_calibration_camera core_cell sim_world sim_scanner sim_sweep sim_scan sim_robot sim_cell sim_calibration sim_calibration_camera
            sim_modbus sim_scanner_stream sim_cell_server
            hal_kuka_rsi hal_gripper_io hal_llt_scanner hal_camera
            daemon_state daemon_devices daemon_operator daemon_artifacts)
  if(TARGET ${lib})
    target_link_libraries(pelletctl PRIVATE ${lib})
  endif()
endforeach()
