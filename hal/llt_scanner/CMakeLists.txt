# hal_llt_scanner: ProfileSource (sim stream client, replay, llt placeholder), the profile stream
# wire format and recording files. Own thread per source; see docs/scanner-stream.md.
add_library(hal_llt_scanner STATIC profile_stream.cpp socket_util.cpp profile_recording.cpp profile_source.cpp llt_buffer.cpp
  sim_profile_source.cpp replay_profile_source.cpp)
pelletcell_module(hal_llt_scanner)
target_link_libraries(hal_llt_scanner PUBLIC core_scan core_config core_common Threads::Threads)
add_subdirectory(fuzz)
