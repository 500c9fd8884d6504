#pragma once
// Internal to core_config (it includes yaml-cpp; nothing outside core/config may include it).
// A strict reader over one YAML map: construction rejects a non-map, duplicate keys and keys not
// in the allowed list (suggesting the closest allowed one); each getter rejects a missing key, a
// wrong type and an out-of-range value. Every error is a ConfigError naming file, line and path.
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/config/source_map.h"

namespace pelletcell::config_detail {

// An interval for a number; an open end excludes its bound.
struct Range {
  double lo = 0, hi = 0;
  bool lo_open = false, hi_open = false;

  bool contains(double value) const;
  std::string to_string() const;  // "[1, 65535]", "(0, 200]"
};
inline Range closed(double lo, double hi) {
  return {lo, hi, false, false};
}
inline Range positive_up_to(double hi) {
  return {0, hi, true, false};
}

// Pure scalar parsers, exposed for tests: a whole plain scalar in decimal, nothing else.
std::optional<double> parse_decimal(std::string_view text);
std::optional<long long> parse_integer(std::string_view text);
// A decimal integer as parse_integer, or 0x / 0X and 1 to 15 hex digits (register addresses, bits).
std::optional<long long> parse_integer_or_hex(std::string_view text);

// Edit distance, for "did you mean" suggestions.
std::size_t edit_distance(std::string_view a, std::string_view b);

class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string path, int line, std::vector<std::string> allowed,
            SourceMap& source);

  double number(const std::string& key, Range range);
  int integer(const std::string& key, long long lo, long long hi);
  long long integer_or_hex(const std::string& key, long long lo, long long hi);  // 4096 or 0x1000
  bool boolean(const std::string& key);
  std::string text(const std::string& key);
  std::string text_or_empty(const std::string& key);  // "" allowed (an explicit empty string)
  std::vector<std::string> text_list(const std::string& key, std::size_t max_items);  // non-empty items
  std::string choice(const std::string& key, const std::vector<std::string>& options);
  MapReader map(const std::string& key, std::vector<std::string> allowed);
  std::vector<MapReader> list_of_maps(const std::string& key, std::size_t min_items,
                                      std::size_t max_items, std::vector<std::string> allowed);

  const std::string& path() const { return path_; }
  std::string child_path(const std::string& key) const;

 private:
  struct Entry {
    YAML::Node value;
    int line = 0;
  };
  const Entry& entry(const std::string& key);  // missing key -> error
  const std::string& plain_scalar(const std::string& key, const char* expected);
  std::string text_strict(const std::string& key);
  template <class T, class Read>
  T recover(Read read, T stand_in);
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

  std::string path_;
  int line_;
  SourceMap* source_;
  std::map<std::string, Entry> entries_;
};

// Describes what a node is, for "expected X, got Y" messages.
std::string describe_node(const YAML::Node& node);

}  // namespace pelletcell::config_detail
