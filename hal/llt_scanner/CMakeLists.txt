# hal_llt_scanner: ProfileSource (sim stream client, replay, llt = scanCONTROL over Aravis), the
# profile stream wire format, recording files and the scanCONTROL GVSP payload decoder. Own thread
# per source; see docs/scanner-stream.md and docs/llt-driver.md.
add_library(hal_llt_scanner STATIC profile_stream.cpp socket_util.cpp profile_recording.cpp profile_source.cpp llt_buffer.cpp
  llt_settings.cpp sim_profile_source.cpp replay_profile_source.cpp)
pelletcell_module(hal_llt_scanner)
target_link_libraries(hal_llt_scanner PUBLIC core_scan core_config core_common Threads::Threads)
# The llt driver is the only TU that sees Aravis/glib (PRIVATE: no glib include path for users).
if(PELLETCELL_WITH_ARAVIS)
  target_sources(hal_llt_scanner PRIVATE llt_aravis_profile_source.cpp)
  target_link_libraries(hal_llt_scanner PRIVATE PkgConfig::ARAVIS)
else()
  target_sources(hal_llt_scanner PRIVATE llt_unavailable.cpp)
endif()
add_subdirectory(fuzz)
