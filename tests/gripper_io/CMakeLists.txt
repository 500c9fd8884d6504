pelletcell_test(NAME test_gripper_world LABEL unit
  SOURCES test_gripper_world.cpp
  LIBS sim_modbus)
pelletcell_test(NAME test_gripper_io LABEL integration TIMEOUT 120
  SOURCES test_driver.cpp test_link_faults.cpp test_watchdog.cpp test_tube_mouth.cpp
  LIBS hal_gripper_io sim_modbus core_config)
pelletcell_test(NAME test_gripper_cli LABEL integration TIMEOUT 120
  SOURCES test_cli.cpp
  LIBS sim_modbus core_config nlohmann_json::nlohmann_json)
add_dependencies(test_gripper_cli pelletcell-sim-modbus)
if(TARGET pelletctl)
  add_dependencies(test_gripper_cli pelletctl)
endif()
