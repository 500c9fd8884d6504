# Optional libFuzzer target (cmake --build B --target fuzz_camera_stream), defined only when clang exists.
# Run: build/hal/camera/fuzz/fuzz_camera_stream -max_total_time=60 NEW_DIR hal/camera/fuzz/corpus
find_program(PELLETCELL_CLANGXX NAMES clang++-14 clang++)
if(NOT PELLETCELL_CLANGXX)
  message(STATUS "fuzz_camera_stream: no clang++ found, skipped")
  return()
endif()
set(fuzz_sources ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_camera_stream.cpp
    ${PROJECT_SOURCE_DIR}/hal/camera/camera_stream.cpp
    ${PROJECT_SOURCE_DIR}/hal/camera/pgm_format.cpp)
set(fuzz_out ${CMAKE_CURRENT_BINARY_DIR}/fuzz_camera_stream)
add_custom_command(OUTPUT ${fuzz_out}
  COMMAND ${PELLETCELL_CLANGXX} -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined
          -I${PROJECT_SOURCE_DIR} ${fuzz_sources} -o ${fuzz_out}
  DEPENDS ${fuzz_sources}
  COMMENT "clang libFuzzer: fuzz_camera_stream")
add_custom_target(fuzz_camera_stream DEPENDS ${fuzz_out})  # not in ALL: build it by name
