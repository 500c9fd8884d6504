pelletcell_test(NAME test_kuka_rsi LABEL unit
  SOURCES test_telegram.cpp test_controller_config.cpp test_reply_judge.cpp
  LIBS hal_kuka_rsi)
pelletcell_test(NAME test_kuka_rsi_link LABEL integration TIMEOUT 300
  SOURCES test_link.cpp test_move.cpp test_scripted_robot.cpp test_standby.cpp test_pinning.cpp
  LIBS hal_kuka_rsi sim_robot spdlog::spdlog)
# Own executable: it replaces the global operator new/delete.
pelletcell_test(NAME test_kuka_rsi_no_allocation LABEL integration TIMEOUT 120
  SOURCES test_no_allocation.cpp
  LIBS hal_kuka_rsi sim_robot)
# pelletctl rsi-move / rsi-config run as processes (the command-line contract).
pelletcell_test(NAME test_kuka_rsi_cli LABEL integration TIMEOUT 180
  SOURCES test_cli.cpp
  LIBS hal_kuka_rsi sim_robot core_config nlohmann_json::nlohmann_json)
if(TARGET pelletctl)
  add_dependencies(test_kuka_rsi_cli pelletctl)
endif()
