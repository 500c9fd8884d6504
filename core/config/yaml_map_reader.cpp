#include "core/config/yaml_map_reader.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <utility>

#include "core/common/error.h"

namespace pelletcell::config_detail {
namespace {

int line_of(const YAML::Node& node, int fallback) {
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? fallback : mark.line + 1;
}

bool is_plain_scalar(const YAML::Node& node) {
  return node.IsScalar() && node.Tag() == "?";
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& name : names) out += (out.empty() ? "" : ", ") + name;
  return out;
}

// The closest allowed key if it is close enough to be a typo, else nothing.
std::optional<std::string> closest(const std::string& key,
                                   const std::vector<std::string>& allowed) {
  std::optional<std::string> best;
  std::size_t best_distance = 0;
  for (const auto& candidate : allowed) {
    const std::size_t distance = edit_distance(key, candidate);
    if (!best || distance < best_distance) {
      best = candidate;
      best_distance = distance;
    }
  }
  const std::size_t tolerance = std::max<std::size_t>(2, key.size() / 3);
  if (best && best_distance <= tolerance) return best;
  return std::nullopt;
}

}  // namespace

bool Range::contains(double value) const {
  const bool above_lo = lo_open ? value > lo : value >= lo;
  const bool below_hi = hi_open ? value < hi : value <= hi;
  return above_lo && below_hi;
}

std::string Range::to_string() const {
  return std::string(lo_open ? "(" : "[") + format_number(lo) + ", " + format_number(hi) +
         (hi_open ? ")" : "]");
}

std::optional<double> parse_decimal(std::string_view text) {
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
    if (!text.empty() && text.front() == '-') return std::nullopt;
  }
  const std::string_view digits = (!text.empty() && text.front() == '-') ? text.substr(1) : text;
  // from_chars also takes "inf" and "nan"; a cell file has no use for either.
  if (digits.empty() ||
      !(std::isdigit(static_cast<unsigned char>(digits.front())) || digits.front() == '.')) {
    return std::nullopt;
  }
  double value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

std::optional<long long> parse_integer(std::string_view text) {
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
    if (!text.empty() && text.front() == '-') return std::nullopt;
  }
  long long value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

std::optional<long long> parse_integer_or_hex(std::string_view text) {
  if (text.size() < 2 || text[0] != '0' || (text[1] != 'x' && text[1] != 'X')) return parse_integer(text);
  const std::string_view digits = text.substr(2);
  constexpr std::size_t kMaxDigits = 15;  // stays inside long long
  if (digits.empty() || digits.size() > kMaxDigits) return std::nullopt;
  // from_chars would take a sign after the prefix ("0x-5").
  if (!std::all_of(digits.begin(), digits.end(), [](char c) { return std::isxdigit(static_cast<unsigned char>(c)); }))
    return std::nullopt;
  long long value = 0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value, 16);
  if (error != std::errc() || end != digits.data() + digits.size()) return std::nullopt;
  return value;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t substitution = diagonal + (a[i - 1] == b[j - 1] ? 0 : 1);
      diagonal = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, substitution});
    }
  }
  return row[b.size()];
}

std::string describe_node(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "an empty value";
  if (node.IsMap()) return "a map";
  if (node.IsSequence()) return "a list";
  if (node.Tag() == "!") return "the quoted string \"" + printable(node.Scalar()) + "\"";
  if (node.Tag() != "?") return "a value tagged " + printable(node.Tag());
  return "'" + printable(node.Scalar()) + "'";
}

MapReader::MapReader(const YAML::Node& node, std::string path, int line,
                     std::vector<std::string> allowed, SourceMap& source)
    : path_(std::move(path)), line_(line), source_(&source) {
  if (!node.IsMap()) {
    source_->fail(line_, path_, "expected a map of keys, got " + describe_node(node));
  }
  for (auto it = node.begin(); it != node.end(); ++it) {
    const int key_line = line_of(it->first, line_);
    if (!is_plain_scalar(it->first)) {
      source_->fail(key_line, path_, "keys must be plain names, got " + describe_node(it->first));
    }
    const std::string key = printable(it->first.Scalar());
    // When collecting, an unknown or repeated key is recorded and skipped (the first one counts).
    try {
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        const auto suggestion = closest(key, allowed);
        source_->fail(key_line, child_path(key),
                      suggestion ? "unknown key (did you mean '" + *suggestion + "'?)"
                                 : "unknown key (expected one of: " + join(allowed) + ")");
      }
      if (entries_.count(key) != 0) {
        source_->fail(
            key_line, child_path(key),
            "duplicate key (first given on line " + std::to_string(entries_[key].line) + ")");
      }
    } catch (const ConfigError& error) {
      if (!source_->collecting()) throw;
      source_->record(error.what());
      continue;
    }
    entries_[key] = Entry{it->second, key_line};
    source_->remember(child_path(key), key_line);
  }
}

std::string MapReader::child_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void MapReader::fail(const std::string& key, const std::string& message) const {
  auto found = entries_.find(key);
  source_->fail(found == entries_.end() ? line_ : found->second.line, child_path(key), message);
}

const MapReader::Entry& MapReader::entry(const std::string& key) {
  auto found = entries_.find(key);
  if (found == entries_.end()) source_->fail(line_, path_, "missing key '" + key + "'");
  return found->second;
}

const std::string& MapReader::plain_scalar(const std::string& key, const char* expected) {
  const Entry& found = entry(key);
  if (!is_plain_scalar(found.value)) {
    fail(key, std::string("expected ") + expected + ", got " + describe_node(found.value));
  }
  return found.value.Scalar();
}

// When collecting, a getter records its error and returns a stand-in so the reader goes on to the
// next key; the stand-in is never used for anything but reading on (cross-field checks run only on
// a file without errors).
template <class T, class Read>
T MapReader::recover(Read read, T stand_in) {
  if (!source_->collecting()) return read();
  try {
    return read();
  } catch (const ConfigError& error) {
    source_->record(error.what());
    return stand_in;
  }
}

double MapReader::number(const std::string& key, Range range) {
  const double stand_in = range.contains(range.lo) ? range.lo : range.contains(range.hi) ? range.hi : 0.5 * (range.lo + range.hi);
  return recover(
      [&] {
        const std::string& text = plain_scalar(key, "a number");
        const auto value = parse_decimal(text);
        if (!value) fail(key, "expected a number, got '" + printable(text) + "'");
        if (!range.contains(*value)) fail(key, text + " is out of range " + range.to_string());
        return *value;
      },
      stand_in);
}

int MapReader::integer(const std::string& key, long long lo, long long hi) {
  return recover(
      [&] {
        const std::string& text = plain_scalar(key, "an integer");
        const auto value = parse_integer(text);
        if (!value) fail(key, "expected an integer, got '" + printable(text) + "'");
        if (*value < lo || *value > hi) {
          fail(key, text + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
        }
        return static_cast<int>(*value);
      },
      static_cast<int>(lo));
}

long long MapReader::integer_or_hex(const std::string& key, long long lo, long long hi) {
  return recover(
      [&] {
        const std::string& text = plain_scalar(key, "an integer");
        const auto value = parse_integer_or_hex(text);
        if (!value) fail(key, "expected an integer (decimal or 0x hex), got '" + printable(text) + "'");
        if (*value < lo || *value > hi) {
          fail(key, text + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
        }
        return *value;
      },
      lo);
}

bool MapReader::boolean(const std::string& key) {
  return recover(
      [&] {
        const std::string& text = plain_scalar(key, "true or false");
        if (text == "true") return true;
        if (text != "false") fail(key, "expected true or false, got '" + printable(text) + "'");
        return false;
      },
      false);
}

std::string MapReader::text_strict(const std::string& key) {
  const Entry& found = entry(key);
  if (!found.value.IsScalar() || (found.value.Tag() != "?" && found.value.Tag() != "!")) {
    fail(key, "expected a string, got " + describe_node(found.value));
  }
  if (found.value.Scalar().empty()) fail(key, "must not be empty");
  return found.value.Scalar();
}

std::string MapReader::text(const std::string& key) {
  return recover([&] { return text_strict(key); }, std::string("?"));
}

std::string MapReader::text_or_empty(const std::string& key) {
  return recover(
      [&] {
        const Entry& found = entry(key);
        if (!found.value.IsScalar() || (found.value.Tag() != "?" && found.value.Tag() != "!")) {
          fail(key, "expected a string (\"\" for none), got " + describe_node(found.value));
        }
        return found.value.Scalar();
      },
      std::string());
}

// Not recovered: a list the reader cannot read leaves nothing to go on with (its caller checks
// the items), so the error ends the section.
std::vector<std::string> MapReader::text_list(const std::string& key, std::size_t max_items) {
  const Entry& found = entry(key);
  if (!found.value.IsSequence()) fail(key, "expected a list, got " + describe_node(found.value));
  if (found.value.size() > max_items) {
    fail(key, "has " + std::to_string(found.value.size()) + " items, at most " + std::to_string(max_items));
  }
  std::vector<std::string> items;
  for (std::size_t i = 0; i < found.value.size(); ++i) {
    const YAML::Node item = found.value[i];
    if (!item.IsScalar() || (item.Tag() != "?" && item.Tag() != "!") || item.Scalar().empty()) {
      fail(key, "item " + std::to_string(i) + " must be a non-empty string, got " + describe_node(item));
    }
    items.push_back(item.Scalar());
  }
  return items;
}

std::string MapReader::choice(const std::string& key, const std::vector<std::string>& options) {
  return recover(
      [&] {
        std::string value = text_strict(key);
        if (std::find(options.begin(), options.end(), value) == options.end()) {
          fail(key, "'" + printable(value) + "' is not one of: " + join(options));
        }
        return value;
      },
      options.front());
}

MapReader MapReader::map(const std::string& key, std::vector<std::string> allowed) {
  const Entry& found = entry(key);
  return MapReader(found.value, child_path(key), found.line, std::move(allowed), *source_);
}

std::vector<MapReader> MapReader::list_of_maps(const std::string& key, std::size_t min_items,
                                               std::size_t max_items,
                                               std::vector<std::string> allowed) {
  const Entry& found = entry(key);
  if (!found.value.IsSequence()) fail(key, "expected a list, got " + describe_node(found.value));
  const std::size_t count = found.value.size();
  if (count < min_items || count > max_items) {
    fail(key, "has " + std::to_string(count) + " items, expected " + std::to_string(min_items) +
                  " to " + std::to_string(max_items));
  }
  std::vector<MapReader> items;
  for (std::size_t i = 0; i < count; ++i) {
    const YAML::Node item = found.value[i];
    const std::string item_path = child_path(key) + "[" + std::to_string(i) + "]";
    const int item_line = line_of(item, found.line);
    source_->remember(item_path, item_line);
    items.emplace_back(item, item_path, item_line, allowed, *source_);
  }
  return items;
}

}  // namespace pelletcell::config_detail
