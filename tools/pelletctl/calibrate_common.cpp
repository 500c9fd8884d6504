#include "tools/pelletctl/calibrate_common.h"

#include <fstream>
#include <iomanip>
#include <sstream>

#include "core/common/error.h"

namespace pelletcell::cli {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileFormatError(path + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out || !(out << text) || !out.flush()) throw FileFormatError(path + ": cannot write");
}

std::string frame_yaml(const KukaFrame& f) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(4) << "{x: " << f.x_mm << ", y: " << f.y_mm
      << ", z: " << f.z_mm << ", " << std::setprecision(5) << "a: " << f.a_deg
      << ", b: " << f.b_deg << ", c: " << f.c_deg << "}";
  return out.str();
}

bool is_simulate_form(const Args& args) {
  if (!args.positional().empty()) throw UsageError("unexpected argument " + args.positional()[0]);
  if (!args.has("--simulate")) return false;
  if (args.has("--input") || args.has("-o"))
    throw UsageError("--simulate writes a session; run again with --input to calibrate");
  return true;
}

}  // namespace pelletcell::cli
