# Optional libFuzzer target (cmake --build B --target fuzz_profile_stream), defined only when clang exists.
# Run: build/hal/llt_scanner/fuzz/fuzz_profile_stream -max_total_time=60 NEW_DIR hal/llt_scanner/fuzz/corpus
find_program(PELLETCELL_CLANGXX NAMES clang++-14 clang++)
if(NOT PELLETCELL_CLANGXX)
  message(STATUS "fuzz_profile_stream: no clang++ found, skipped")
  return()
endif()
set(fuzz_sources ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_profile_stream.cpp
    ${PROJECT_SOURCE_DIR}/hal/llt_scanner/profile_stream.cpp
    ${PROJECT_SOURCE_DIR}/hal/llt_scanner/profile_recording.cpp
    ${PROJECT_SOURCE_DIR}/core/scan/profile_codec.cpp)
set(fuzz_out ${CMAKE_CURRENT_BINARY_DIR}/fuzz_profile_stream)
add_custom_command(OUTPUT ${fuzz_out}
  COMMAND ${PELLETCELL_CLANGXX} -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined
          -I${PROJECT_SOURCE_DIR} -I/usr/include/eigen3 ${fuzz_sources} -o ${fuzz_out}
  DEPENDS ${fuzz_sources}
  COMMENT "clang libFuzzer: fuzz_profile_stream")
add_custom_target(fuzz_profile_stream DEPENDS ${fuzz_out})  # not in ALL: build it by name

# fuzz_llt_buffer: the scanCONTROL GVSP payload decoder of the llt driver (no Aravis needed).
# Run: build/hal/llt_scanner/fuzz/fuzz_llt_buffer -max_total_time=60 NEW_DIR hal/llt_scanner/fuzz/corpus_llt
set(llt_fuzz_sources ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_llt_buffer.cpp
    ${PROJECT_SOURCE_DIR}/hal/llt_scanner/llt_buffer.cpp
    ${PROJECT_SOURCE_DIR}/core/scan/profile_codec.cpp
    ${PROJECT_SOURCE_DIR}/core/scan/sensor_clock.cpp)
set(llt_fuzz_out ${CMAKE_CURRENT_BINARY_DIR}/fuzz_llt_buffer)
add_custom_command(OUTPUT ${llt_fuzz_out}
  COMMAND ${PELLETCELL_CLANGXX} -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined
          -I${PROJECT_SOURCE_DIR} ${llt_fuzz_sources} -o ${llt_fuzz_out}
  DEPENDS ${llt_fuzz_sources} ${CMAKE_CURRENT_SOURCE_DIR}/llt_fuzz_input.h
          ${PROJECT_SOURCE_DIR}/hal/llt_scanner/llt_buffer.h
  COMMENT "clang libFuzzer: fuzz_llt_buffer")
add_custom_target(fuzz_llt_buffer DEPENDS ${llt_fuzz_out})  # not in ALL: build it by name
