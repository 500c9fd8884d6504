#pragma once
// Helpers for the config tests: the shipped sim-cell.yaml as text, edits of it, and the message a
// parse raises. Line numbers are found by searching the text, never copied from a run.
#include <catch2/catch.hpp>

#include <fstream>
#include <iterator>
#include <string>

#include "core/common/error.h"
#include "core/config/config_loader.h"

namespace pelletcell::test {

inline std::string sim_cell_path() {
  return std::string(PELLETCELL_SOURCE_DIR) + "/config/sim-cell.yaml";
}

inline std::string sim_cell_text() {
  std::ifstream file(sim_cell_path());
  REQUIRE(file.is_open());
  return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
}

// 1-based line of the only line containing needle.
inline int line_of(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  REQUIRE(at != std::string::npos);
  REQUIRE(text.find(needle, at + 1) == std::string::npos);
  int line = 1;
  for (std::size_t i = 0; i < at; ++i) line += text[i] == '\n' ? 1 : 0;
  return line;
}

inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  REQUIRE(text.find(from, at + 1) == std::string::npos);
  return text.replace(at, from.size(), to);
}

// text with the value of `key` on its line ("\n  key: value  # ...") set to `value`, whatever it
// was: for keys that appear once at that indent (robot.rsi_cpu ...), so that the shipped value
// may change without breaking the edit.
inline std::string with_value(std::string text, const std::string& key, const std::string& value) {
  const std::string needle = "\n  " + key + ": ";
  const auto at = text.find(needle);
  REQUIRE(at != std::string::npos);
  REQUIRE(text.find(needle, at + 1) == std::string::npos);
  const auto begin = at + needle.size();
  const auto end = text.find_first_of(" #\n", begin);
  return text.replace(begin, end - begin, value);
}

// The ConfigError message of parsing text; fails the test if it parses.
inline std::string config_error(const std::string& text, const std::string& name = "cell.yaml") {
  try {
    parse_cell_config(text, name);
  } catch (const ConfigError& error) {
    return error.what();
  }
  FAIL("expected a ConfigError, but the text parsed");
  return {};
}

inline std::string at_line(const std::string& file, int line) {
  return file + ":" + std::to_string(line) + ": ";
}

}  // namespace pelletcell::test
