#pragma once
// Loads and validates a cell description. Every error is a ConfigError whose message names the
// file, the line and the key path, e.g. "cell.yaml:12: robot.rsi_port: 70000 is out of range
// [1, 65535]". Unknown keys, missing keys, wrong types and out-of-range values are all errors.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/error.h"  // ConfigError, which every function here throws
#include "core/config/cell_config.h"

namespace pelletcell {

CellConfig load_cell_config(const std::string& path);
CellConfig parse_cell_config(std::string_view yaml_text, const std::string& source_name);

// Every problem of a cell file at once (pelletctl check-config), each message as the loader would
// raise it. After an error the reader goes on with the next key, or with the next section when the
// error leaves nothing to read on (a section that is not a map, a bad list); the cross-field checks
// run only on a file whose keys all read cleanly and report their first problem, as the loader does.
// config is set exactly when errors is empty; never throws a ConfigError.
struct CellConfigCheck {
  std::optional<CellConfig> config;
  std::vector<std::string> errors;
};
CellConfigCheck check_cell_config_file(const std::string& path);
CellConfigCheck check_cell_config_text(std::string_view yaml_text, const std::string& source_name);

// The default simulated cell: $PELLETCELL_CONFIG if set, else config/sim-cell.yaml of the
// source tree this binary was built from, else /etc/pelletcell/sim-cell.yaml.
std::string default_config_path();

}  // namespace pelletcell
