#pragma once
// What the calibrate-* commands (scanner, camera, tcp) share: reading the session file and
// writing their outputs (a failure is a FileFormatError: exit 3), the KUKA frame as the cell
// file writes it, and the checks made before choosing the --simulate or the --input form.
#include <string>

#include "core/geometry/kuka.h"
#include "tools/pelletctl/args.h"

namespace pelletcell::cli {

std::string read_text(const std::string& path);
void write_text(const std::string& path, const std::string& text);

// {x: .., y: .., z: .., a: .., b: .., c: ..}: 4 decimals for mm, 5 for deg.
std::string frame_yaml(const KukaFrame& f);

// Refuses positional arguments, and --simulate (which writes a session) beside --input or -o.
// True for the --simulate form.
bool is_simulate_form(const Args& args);

}  // namespace pelletcell::cli
