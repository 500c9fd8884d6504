# daemon_fake_devices: CellDevices without a cell, for process tests of pelletcelld.
if(TARGET core_cell)
  add_library(daemon_fake_devices STATIC fake_cell_devices.cpp)
  pelletcell_module(daemon_fake_devices)
  target_link_libraries(daemon_fake_devices PUBLIC core_cell core_common)
endif()
