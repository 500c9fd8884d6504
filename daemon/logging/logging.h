#pragma once
// The daemon logs to stderr. Under systemd ($JOURNAL_STREAM names our stderr) journald adds
// its own timestamps, so lines drop spdlog's and start with "<N>" (syslog priority) instead,
// which journald turns into the entry's level.
#include <optional>
#include <string>
#include <string_view>

namespace pelletcell::daemon {

// Levels as in the config: trace debug info warn error critical off.
bool is_log_level(std::string_view level);
// syslog priority for an spdlog level name (trace/debug 7, info 6, warn 4, error 3, critical 2).
int syslog_priority(std::string_view level);

// Does $JOURNAL_STREAM ("DEV:INODE") name the file behind fd 2?
bool stderr_is_journal();
// Pure form: journal_stream as in the environment; dev/inode of stderr.
bool journal_stream_matches(const char* journal_stream, unsigned long long dev, unsigned long long inode);

// Installs the default logger "pelletcelld". Throws ConfigError on an unknown level.
void setup_logging(std::string_view level, bool journal);
// Returns "" when set, else why not.
std::string set_log_level(std::string_view level);
std::string log_level();

}  // namespace pelletcell::daemon
