#pragma once
// An OperatorBackend that records what the socket asked and answers with fixed, recognisable
// JSON, so a test can tell which backend call produced a reply.
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "daemon/operator/operator_backend.h"

namespace pelletcell::daemon::test {

class FakeBackend : public OperatorBackend {
 public:
  std::string command(std::string_view name) override {
    const std::lock_guard lock(mutex);
    commands.emplace_back(name);
    if (refused.count(std::string(name))) return "state faulted does not allow " + std::string(name);
    return "";
  }
  std::string status_json() override { return R"({"state":"idle","source":"status"})"; }
  std::string stats_json() override { return R"({"inserted":3,"source":"stats"})"; }
  std::string tubes_json() override { return R"({"tubes":[1,2],"source":"tubes"})"; }
  std::string set_log_level(std::string_view level) override {
    const std::lock_guard lock(mutex);
    if (level != "debug" && level != "info") return "unknown level";
    levels.emplace_back(level);
    return "";
  }
  std::vector<std::string> seen_commands() {
    const std::lock_guard lock(mutex);
    return commands;
  }

  std::mutex mutex;
  std::vector<std::string> commands;
  std::vector<std::string> levels;
  std::set<std::string> refused;
};

}  // namespace pelletcell::daemon::test
