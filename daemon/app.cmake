# pelletcelld: the daemon executable. Wires the controller (core_cell), the journal store
# (daemon_state), the devices (daemon_devices, or daemon_fake_devices with --devices fake), the
# operator socket, notify and logging; the run artifacts when daemon_artifacts is built.
if(TARGET core_cell AND TARGET daemon_state AND TARGET daemon_fake_devices)
  add_executable(pelletcelld main.cpp)
  pelletcell_module(pelletcelld)
  target_link_libraries(pelletcelld PRIVATE core_cell core_config daemon_state daemon_fake_devices
    daemon_operator daemon_operator_cell daemon_notify daemon_liveness daemon_logging
    spdlog::spdlog Threads::Threads)
  if(TARGET daemon_devices AND TARGET daemon_operator_devices)
    target_link_libraries(pelletcelld PRIVATE daemon_devices daemon_operator_devices)
    target_compile_definitions(pelletcelld PRIVATE PELLETCELL_REAL_DEVICES=1)
  endif()
  if(TARGET daemon_artifacts)
    target_link_libraries(pelletcelld PRIVATE daemon_artifacts)
    target_compile_definitions(pelletcelld PRIVATE PELLETCELL_RUN_ARTIFACTS=1)
  endif()
  include(GNUInstallDirs)
  install(TARGETS pelletcelld RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  # The unit names /usr/local/bin/pelletcelld (the default prefix); other prefixes get a copy
  # with their own path.
  file(READ ${PROJECT_SOURCE_DIR}/systemd/pelletcelld.service unit_text)
  string(REPLACE "/usr/local/bin/pelletcelld" "${CMAKE_INSTALL_FULL_BINDIR}/pelletcelld" unit_text "${unit_text}")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/pelletcelld.service "${unit_text}")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/systemd/pelletcelld.service)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pelletcelld.service DESTINATION lib/systemd/system)
  install(FILES ${PROJECT_SOURCE_DIR}/systemd/pelletcell.sysusers.conf
          DESTINATION lib/sysusers.d RENAME pelletcell.conf)
  install(FILES ${PROJECT_SOURCE_DIR}/systemd/pelletcell.tmpfiles.conf
          DESTINATION lib/tmpfiles.d RENAME pelletcell.conf)
endif()
