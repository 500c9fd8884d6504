#pragma once
// What a command-line test gets back from running a built program: exit code and both streams.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace test_support {

struct Run {
  int exit_code;
  std::string out, err;
};

// The whole file, or "" when it cannot be read.
inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace test_support
