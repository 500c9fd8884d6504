#pragma once
// Internal to core_config (includes yaml-cpp). The per-section readers of a cell file: each top-level
// section into its part of CellConfig with the key checks of docs/config.md. The file and its one
// document (config_loader.cpp, yaml_document.h) and the cross-field checks (config_checks.h) are
// elsewhere.
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <string>

#include "core/config/cell_config.h"
#include "core/config/source_map.h"
#include "core/config/yaml_map_reader.h"

namespace pelletcell::config_detail {

constexpr double kMaxCoordinateMm = 10000;  // anything further is a typo, not a cell

// Shared by several sections.
KukaFrame read_frame(MapReader& parent, const std::string& key);
Eigen::Vector3d read_point(MapReader& point);
std::uint16_t read_port(MapReader& section, const std::string& key);

// The scanner section with its scanCONTROL keys (scanner_section.cpp).
ScannerSpec read_scanner(MapReader& root, const SourceMap& source);

// Every section of the document, in file order. When `source` is collecting, an error that ends one
// section's reading is recorded and the next section read.
CellConfig read_cell(const YAML::Node& document, SourceMap& source);

}  // namespace pelletcell::config_detail
