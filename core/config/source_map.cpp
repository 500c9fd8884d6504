#include "core/config/source_map.h"

#include <charconv>
#include <cmath>

#include "core/common/error.h"

namespace pelletcell::config_detail {

void SourceMap::fail(int line, const std::string& path, const std::string& message) const {
  std::string text = file_;
  if (line > 0) {
    text += ':';  // appended in two steps: GCC 12 warns falsely (-Wrestrict) on ":" + string
    text += std::to_string(line);
  }
  text += ": ";
  if (!path.empty()) text += path + ": ";
  throw ConfigError(text + message);
}

void SourceMap::fail_at(const std::string& path, const std::string& message) const {
  auto found = line_of_.find(path);
  fail(found == line_of_.end() ? 0 : found->second, path, message);
}

void SourceMap::report_at(const std::string& path, const std::string& message) const {
  if (!collecting()) fail_at(path, message);
  try {
    fail_at(path, message);
  } catch (const ConfigError& error) {
    record(error.what());
  }
}

std::string printable(std::string_view text) {
  constexpr std::size_t kMaxShown = 40;
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < kMaxShown; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      constexpr char kHex[] = "0123456789abcdef";
      out += std::string("\\x") + kHex[c >> 4] + kHex[c & 0xf];
    }
  }
  if (text.size() > kMaxShown) out += "...";
  return out;
}

std::string format_number(double value) {
  if (!std::isfinite(value)) return std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf");
  char buffer[64];
  // Plain digits for everyday magnitudes ("700000", not "7e+05"); exponents only at the extremes.
  const double magnitude = std::fabs(value);
  const bool everyday = magnitude == 0 || (magnitude >= 1e-6 && magnitude < 1e15);
  auto [end, error] =
      std::to_chars(buffer, buffer + sizeof buffer, value,
                    everyday ? std::chars_format::fixed : std::chars_format::general);
  if (error != std::errc()) return "?";
  return std::string(buffer, end);
}

}  // namespace pelletcell::config_detail
