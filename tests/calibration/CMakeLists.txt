pelletcell_test(NAME test_calibration LABEL unit
  SOURCES test_sphere_solver.cpp
  LIBS core_calibration)
