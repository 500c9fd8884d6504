// Loading a cell file: the file itself (a regular file, at most 1 MiB), its one YAML document, the
// per-section readers (section_readers.h) and then the cross-field checks; also the collecting
// check of every error at once. yaml-cpp stays inside core/config.
#include "core/config/config_loader.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/common/error.h"
#include "core/config/config_checks.h"
#include "core/config/yaml_document.h"
#include "core/config/section_readers.h"

namespace pelletcell {
namespace {

using config_detail::read_cell;
using config_detail::SourceMap;

CellConfig parse_with(std::string_view yaml_text, SourceMap& source) {
  CellConfig config;
  try {
    config = read_cell(config_detail::parse_single_document(yaml_text, source), source);
  } catch (const YAML::Exception& error) {
    // Should not happen (the reader checks node kinds first); keep it a ConfigError regardless.
    source.fail(error.mark.is_null() ? 0 : error.mark.line + 1, "", error.msg);
  }
  // Cross-field checks on stand-ins would report what is not in the file.
  if (source.recorded() == 0) config_detail::check_cell_config(config, source);
  return config;
}

std::string read_cell_file(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    const bool exists = std::filesystem::exists(path, error);
    throw ConfigError(
        path + ": cannot read cell config: " + (exists ? "not a regular file" : "no such file"));
  }
  // A cell file is a few kB; anything this large is the wrong file, not a cell.
  constexpr std::uintmax_t kMaxFileBytes = 1 << 20;
  if (const auto bytes = std::filesystem::file_size(path, error); !error && bytes > kMaxFileBytes) {
    throw ConfigError(path + ": cannot read cell config: " + std::to_string(bytes) +
                      " bytes is larger than the 1 MiB a cell file may have");
  }
  std::ifstream file(path, std::ios::binary);
  if (!file.is_open()) {
    throw ConfigError(path + ": cannot read cell config: " + std::strerror(errno));
  }
  std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (file.bad()) throw ConfigError(path + ": cannot read cell config: read error");
  return text;
}

}  // namespace

CellConfig parse_cell_config(std::string_view yaml_text, const std::string& source_name) {
  SourceMap source(source_name);
  return parse_with(yaml_text, source);
}

CellConfig load_cell_config(const std::string& path) {
  return parse_cell_config(read_cell_file(path), path);
}

CellConfigCheck check_cell_config_text(std::string_view yaml_text, const std::string& source_name) {
  CellConfigCheck out;
  SourceMap source(source_name);
  source.collect_into(&out.errors);
  try {
    CellConfig config = parse_with(yaml_text, source);
    if (out.errors.empty()) out.config = std::move(config);
  } catch (const ConfigError& error) {
    out.errors.push_back(error.what());  // the document as a whole, or the first cross-field check
  }
  return out;
}

CellConfigCheck check_cell_config_file(const std::string& path) {
  std::string text;
  try {
    text = read_cell_file(path);
  } catch (const ConfigError& error) {
    CellConfigCheck out;
    out.errors.push_back(error.what());
    return out;
  }
  return check_cell_config_text(text, path);
}

std::string default_config_path() {
  if (const char* from_environment = std::getenv("PELLETCELL_CONFIG");
      from_environment != nullptr && *from_environment != '\0') {
    return from_environment;
  }
  const std::string in_tree = std::string(PELLETCELL_CONFIG_SOURCE_DIR) + "/config/sim-cell.yaml";
  std::error_code error;
  if (std::filesystem::is_regular_file(in_tree, error)) return in_tree;
  return "/etc/pelletcell/sim-cell.yaml";
}

}  // namespace pelletcell
