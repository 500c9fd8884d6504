#pragma once
// A fresh directory under /tmp for one test's sockets, removed afterwards. Short paths: Unix
// socket names are limited to 107 bytes.
#include <cstdlib>
#include <filesystem>
#include <string>

namespace pelletcell::daemon::test {

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    char name[] = "/tmp/pcd-XXXXXX";
    path = mkdtemp(name);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

}  // namespace pelletcell::daemon::test
