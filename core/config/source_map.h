#pragma once
// Internal to core_config. Remembers the line of every key read from one file, so that any check,
// including cross-field checks run after reading, can raise a ConfigError of the form
// "<file>:<line>: <key.path>: <message>".
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace pelletcell::config_detail {

class SourceMap {
 public:
  explicit SourceMap(std::string file) : file_(std::move(file)) {}

  const std::string& file() const { return file_; }
  void remember(const std::string& path, int line) { line_of_[path] = line; }

  // line is 1-based; 0 means "no line known" and is left out of the message.
  [[noreturn]] void fail(int line, const std::string& path, const std::string& message) const;
  // As fail(), at the line where `path` was read.
  [[noreturn]] void fail_at(const std::string& path, const std::string& message) const;

  // Collecting (check_cell_config_text): readers that can go on after an error record it here and
  // continue; fail() still throws, for the caller to record and skip what it was reading.
  void collect_into(std::vector<std::string>* errors) { errors_ = errors; }
  bool collecting() const { return errors_ != nullptr; }
  void record(const std::string& message) const { errors_->push_back(message); }
  std::size_t recorded() const { return errors_ == nullptr ? 0 : errors_->size(); }
  // As fail_at(), but when collecting the error is recorded and the reader goes on.
  void report_at(const std::string& path, const std::string& message) const;

 private:
  std::string file_;
  std::map<std::string, int> line_of_;
  std::vector<std::string>* errors_ = nullptr;
};

// Text as a message may quote it: at most 40 characters, control and non-ASCII bytes as \xNN.
std::string printable(std::string_view text);

// A number as a message shows it: shortest form that round-trips, no trailing zeros.
std::string format_number(double value);

}  // namespace pelletcell::config_detail
