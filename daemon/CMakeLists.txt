# daemon: pelletcelld, the cell state machine host (issue 6). Each module folder that has a
# CMakeLists.txt is added; the executable itself is declared in daemon/app.cmake when present.
pelletcell_add_subdirs(state devices fake_devices operator notify logging artifacts)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/app.cmake)
endif()
