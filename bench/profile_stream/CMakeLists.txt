# Profile stream throughput and CPU per profile over loopback TCP, both transfer modes, against
# the 500 Hz the scanner needs, with the bare codec as baseline (docs/scanner-stream.md).
if(TARGET sim_scanner_stream AND TARGET hal_llt_scanner)
  add_executable(profile_stream_bench profile_stream_bench.cpp)
  target_include_directories(profile_stream_bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(profile_stream_bench PRIVATE hal_llt_scanner sim_scanner_stream pelletcell_warnings)
endif()
