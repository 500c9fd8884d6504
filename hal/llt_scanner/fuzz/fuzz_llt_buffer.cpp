// libFuzzer target for the scanCONTROL GVSP payload decoder (hal/llt_scanner/llt_buffer.h): the
// input layout and the invariants are in llt_fuzz_input.h. Build: cmake --build B --target
// fuzz_llt_buffer (clang); seeds in corpus_llt/, replayed by test_llt_scanner.
#include <cstddef>
#include <cstdint>

#include "hal/llt_scanner/fuzz/llt_fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  pelletcell::scanner::llt::fuzz::run_fuzz_input({data, size});
  return 0;
}
