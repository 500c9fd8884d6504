#pragma once
// The TCP (pivot) calibration session file (JSON, docs/calibration.md): the flange poses (KUKA
// x y z a b c, mm/deg, as the controller shows them with tool 0) at which the tool tip touched
// one fixed point, and optionally the nominal T_flange_tcp. Simulated sessions also record the
// truth (never used by the fit). Parsing works on text.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/geometry/kuka.h"

namespace pelletcell {

struct TcpSession {
  std::vector<KukaFrame> T_base_flange;
  std::optional<KukaFrame> nominal_T_flange_tcp;
  std::optional<KukaFrame> true_T_flange_tcp;
  std::optional<Eigen::Vector3d> true_pivot_base_mm;
};

// Throws FileFormatError naming `source` and the JSON path of the first bad element
// ("s.json: poses[2].T_base_flange.b: expected a number, got string").
TcpSession parse_tcp_session(std::string_view json_text, const std::string& source);
std::string format_tcp_session(const TcpSession& session);

}  // namespace pelletcell
