#include "daemon/logging/logging.h"

#include <sys/stat.h>

#include <array>
#include <charconv>
#include <cstdlib>
#include <cstring>

#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include "core/common/error.h"

namespace pelletcell::daemon {
namespace {

constexpr std::array<std::string_view, 7> kLevels = {"trace", "debug", "info", "warn",
                                                     "error", "critical", "off"};

spdlog::level::level_enum to_spdlog(std::string_view level) {
  for (std::size_t i = 0; i < kLevels.size(); ++i) {
    if (kLevels[i] == level) return static_cast<spdlog::level::level_enum>(i);
  }
  throw ConfigError("unknown log level '" + std::string(level) +
                    "' (trace debug info warn error critical off)");
}

// "%*" in the pattern: the message's syslog priority, for journald.
class PriorityFlag : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg& msg, const std::tm&, spdlog::memory_buf_t& dest) override {
    const auto name = spdlog::level::to_string_view(msg.level);
    const int priority = syslog_priority(std::string_view(name.data(), name.size()));
    const char text[3] = {'<', static_cast<char>('0' + priority), '>'};
    dest.append(text, text + 3);
  }
  std::unique_ptr<custom_flag_formatter> clone() const override {
    return std::make_unique<PriorityFlag>();
  }
};

}  // namespace

bool is_log_level(std::string_view level) {
  for (const auto l : kLevels) {
    if (l == level) return true;
  }
  return false;
}

int syslog_priority(std::string_view level) {
  if (level == "trace" || level == "debug") return 7;
  if (level == "info") return 6;
  if (level == "warning" || level == "warn") return 4;
  if (level == "error") return 3;
  if (level == "critical") return 2;
  return 6;
}

bool journal_stream_matches(const char* journal_stream, unsigned long long dev, unsigned long long inode) {
  if (journal_stream == nullptr) return false;
  const char* end = journal_stream + std::strlen(journal_stream);
  const char* colon = std::find(journal_stream, end, ':');
  if (colon == end) return false;
  unsigned long long want_dev = 0, want_inode = 0;
  const auto a = std::from_chars(journal_stream, colon, want_dev);
  const auto b = std::from_chars(colon + 1, end, want_inode);
  if (a.ec != std::errc() || a.ptr != colon || b.ec != std::errc() || b.ptr != end) return false;
  return want_dev == dev && want_inode == inode;
}

bool stderr_is_journal() {
  struct stat info {};
  if (fstat(2, &info) != 0) return false;
  return journal_stream_matches(std::getenv("JOURNAL_STREAM"), info.st_dev, info.st_ino);
}

void setup_logging(std::string_view level, bool journal) {
  const auto spd_level = to_spdlog(level);
  auto logger = spdlog::stderr_logger_mt("pelletcelld");
  auto formatter = std::make_unique<spdlog::pattern_formatter>();
  if (journal) {
    formatter->add_flag<PriorityFlag>('*').set_pattern("%*[%n] %v");
  } else {
    formatter->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%l] [%t] %v");
  }
  logger->set_formatter(std::move(formatter));
  logger->set_level(spd_level);
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

std::string set_log_level(std::string_view level) {
  if (!is_log_level(level)) {
    return "unknown log level '" + std::string(level) + "' (trace debug info warn error critical off)";
  }
  spdlog::set_level(to_spdlog(level));
  spdlog::info("log level set to {}", level);
  return "";
}

std::string log_level() {
  const auto name = spdlog::level::to_string_view(spdlog::get_level());
  return std::string(name.data(), name.size());
}

}  // namespace pelletcell::daemon
