pelletcell_test(NAME test_calibration LABEL unit
  SOURCES test_sphere_solver.cpp test_sphere_sim.cpp test_sphere_sim_calibration.cpp
    test_sphere_session_json.cpp
  LIBS core_calibration sim_calibration)
