// Replays fuzz_llt_buffer's corpus (hal/llt_scanner/fuzz/corpus_llt: seeds and any crashers found,
// committed as files) through the same harness as the fuzz target (llt_fuzz_input.h), so every
// build checks the invariants on them. The seeds also have known outcomes, so a decoder that
// refuses everything, or accepts a cut payload, fails here.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

#include "hal/llt_scanner/fuzz/llt_fuzz_input.h"

using namespace pelletcell::scanner::llt;

TEST_CASE("every llt corpus file goes through the decoder without a crash", "[llt][fuzz]") {
  const std::filesystem::path corpus =
      std::filesystem::path(PELLETCELL_SOURCE_DIR) / "hal/llt_scanner/fuzz/corpus_llt";
  REQUIRE(std::filesystem::is_directory(corpus));
  // file -> profiles decoded (0: refused with a ProtocolError)
  const std::map<std::string, std::size_t> expected{{"partial_xz_8pts.bin", 1}, {"full_2pts.bin", 1},
                                                    {"container_3rows.bin", 3}, {"container_cut.bin", 0},
                                                    {"garbage.bin", 0}, {"partial_clock_cycle_8191.bin", 1}};
  std::size_t files = 0, known = 0;
  for (const auto& entry : std::filesystem::directory_iterator(corpus)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string name = entry.path().filename().string();
    INFO(name);
    const fuzz::FuzzOutcome outcome = fuzz::run_fuzz_input(bytes);
    if (const auto it = expected.find(name); it != expected.end()) {
      CHECK(outcome.decoded == (it->second > 0));
      CHECK(outcome.profiles == it->second);
      ++known;
    }
    ++files;
  }
  CHECK(known == expected.size());
  CHECK(files >= expected.size());
}
