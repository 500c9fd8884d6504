pelletcell_test(NAME test_picking LABEL unit
  SOURCES test_pick_planner.cpp test_sequential_batch.cpp test_batch_contacts.cpp
  LIBS core_picking core_detection_common)
