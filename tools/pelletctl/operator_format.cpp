#include "tools/pelletctl/operator_format.h"

#include <nlohmann/json.hpp>

#include <iomanip>
#include <sstream>

namespace pelletcell::cli {
namespace {

using nlohmann::json;

std::string text_of(const json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_float()) {
    std::ostringstream out;
    out << std::fixed << std::setprecision(2) << value.get<double>();
    return out.str();
  }
  return value.dump();
}

// Every key of an object as "key  value" lines; nested objects indented.
void write_object(std::ostringstream& out, const json& object, int indent) {
  std::size_t width = 0;
  for (const auto& [key, value] : object.items()) width = std::max(width, key.size());
  for (const auto& [key, value] : object.items()) {
    out << std::string(static_cast<std::size_t>(indent), ' ') << key;
    if (value.is_object() && !value.empty()) {
      out << "\n";
      write_object(out, value, indent + 2);
      continue;
    }
    out << std::string(width - key.size() + 2, ' ') << text_of(value) << "\n";
  }
}

std::string format_status(const json& s) {
  std::ostringstream out;
  out << "state      " << text_of(s.value("state", json("?")));
  if (const auto cause = s.value("cause", std::string()); !cause.empty()) out << " (" << cause << ")";
  if (s.contains("since_s")) out << ", for " << text_of(s["since_s"]) << " s";
  out << "\n";
  if (const auto fault = s.value("fault", std::string()); !fault.empty()) out << "fault      " << fault << "\n";
  if (s.contains("held_detection") && !s["held_detection"].is_null()) {
    out << "holding    detection " << text_of(s["held_detection"]) << "\n";
  }
  if (s.contains("batch_left")) out << "batch left " << text_of(s["batch_left"]) << "\n";
  if (s.contains("counters") && s["counters"].is_object()) {
    const json& c = s["counters"];
    out << "counts     scans " << c.value("scans", 0) << ", picks " << c.value("picks_attempted", 0)
        << " (" << c.value("picks_ok", 0) << " ok, " << c.value("failed_picks", 0) << " failed), inserted "
        << c.value("inserted", 0) << ", dropped " << c.value("dropped", 0) << "\n";
  }
  if (s.contains("tube_fill")) out << "tubes      " << s["tube_fill"].dump() << "\n";
  if (s.contains("devices") && s["devices"].is_object() && s["devices"].contains("camera") &&
      s["devices"]["camera"].is_object()) {
    // Optional device: one line says whether pictures are being taken, and why not.
    const json& camera = s["devices"]["camera"];
    out << "camera     " << text_of(camera.value("state", json("?")));
    if (const auto device = camera.value("device", std::string()); !device.empty()) out << ", " << device;
    if (camera.value("frames", 0) > 0) {
      out << ", " << camera.value("width", 0) << "x" << camera.value("height", 0) << ", "
          << camera.value("frames", 0) << " frames";
    }
    const std::string state = camera.value("state", std::string());
    if (const auto error = camera.value("last_error", std::string()); !error.empty() && state != "connected") {
      out << ": " << error;
    }
    out << "\n";
  }
  if (s.contains("devices") && s["devices"].is_object()) {
    out << "devices\n";
    write_object(out, s["devices"], 2);
  }
  return out.str();
}

std::string format_tubes(const json& t) {
  std::ostringstream out;
  if (!t.contains("tubes") || !t["tubes"].is_array()) {
    write_object(out, t, 0);
    return out.str();
  }
  out << "tube  fill  capacity  mark\n";
  int index = 0;
  for (const json& tube : t["tubes"]) {
    out << std::setw(4) << index++ << "  " << std::setw(4) << text_of(tube.value("fill", json(0)))
        << "  " << std::setw(8) << text_of(tube.value("capacity", json(0))) << "  "
        << text_of(tube.value("mark", json("ok"))) << "\n";
  }
  return out.str();
}

}  // namespace

std::string format_result(std::string_view cmd, const std::string& result_json) {
  json result;
  try {
    result = json::parse(result_json);
  } catch (const json::parse_error&) {
    return result_json + "\n";
  }
  if (cmd == "status" && result.is_object()) return format_status(result);
  if (cmd == "tubes" && result.is_object()) return format_tubes(result);
  if (result.is_object() && result.contains("accepted")) return std::string(cmd) + ": accepted\n";
  std::ostringstream out;
  if (result.is_object()) {
    write_object(out, result, 0);
  } else {
    out << text_of(result) << "\n";
  }
  return out.str();
}

std::string format_event(const std::string& event_json) {
  json event;
  try {
    event = json::parse(event_json);
  } catch (const json::parse_error&) {
    return event_json + "\n";
  }
  if (!event.is_object()) return event_json + "\n";
  std::ostringstream out;
  out << text_of(event.value("kind", json("event")));
  if (event.contains("from") && event.contains("to")) {
    out << " " << text_of(event["from"]) << " -> " << text_of(event["to"]);
  }
  for (const auto& [key, value] : event.items()) {
    if (key == "kind" || key == "from" || key == "to" || key == "seq" || key == "t_ns") continue;
    out << " " << key << "=" << text_of(value);
  }
  out << "\n";
  return out.str();
}

}  // namespace pelletcell::cli
