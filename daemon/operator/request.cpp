#include "daemon/operator/request.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>

#include "core/common/error.h"

namespace pelletcell::daemon {
namespace {

constexpr std::array<std::string_view, 13> kCommands = {
    "status", "start", "pause", "resume", "stop", "home", "scan",
    "reset", "tubes", "stats", "events", "shutdown", "log_level"};

std::string known_list() {
  std::string out;
  for (const auto c : kCommands) {
    if (!out.empty()) out += ' ';
    out += c;
  }
  return out;
}

}  // namespace

std::span<const std::string_view> known_commands() { return kCommands; }

bool is_known_command(std::string_view cmd) {
  return std::find(kCommands.begin(), kCommands.end(), cmd) != kCommands.end();
}

ParsedRequest parse_request(std::string_view line) {
  ParsedRequest parsed;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(line.begin(), line.end());
  } catch (const nlohmann::json::parse_error& e) {
    parsed.error = std::string("malformed JSON: ") + e.what();
    return parsed;
  }
  if (!j.is_object()) {
    parsed.error = "a request is a JSON object like {\"id\":1,\"cmd\":\"status\"}";
    return parsed;
  }
  const auto id = j.find("id");
  if (id == j.end() || !(id->is_number_integer() || id->is_number_unsigned() || id->is_string())) {
    parsed.error = "a request needs an \"id\" (integer or string)";
    return parsed;
  }
  parsed.id_json = id->dump();
  const auto cmd = j.find("cmd");
  if (cmd == j.end() || !cmd->is_string()) {
    parsed.error = "a request needs a \"cmd\" string; known commands: " + known_list();
    return parsed;
  }
  Request request{parsed.id_json, cmd->get<std::string>(), {}};
  if (!is_known_command(request.cmd)) {
    parsed.error = "unknown command '" + request.cmd + "'; known commands: " + known_list();
    return parsed;
  }
  if (request.cmd == "log_level") {
    const auto level = j.find("level");
    if (level == j.end() || !level->is_string()) {
      parsed.error = "log_level needs a \"level\" string (trace debug info warn error critical off)";
      return parsed;
    }
    request.level = level->get<std::string>();
  }
  parsed.request = std::move(request);
  return parsed;
}

std::string reply_ok(std::string_view id_json, std::string_view result_json) {
  std::string out = "{\"id\":";
  out.append(id_json).append(",\"ok\":true,\"result\":").append(result_json).append("}\n");
  return out;
}

std::string reply_error(std::string_view id_json, std::string_view message) {
  // Messages may quote parts of the request: dump() escapes them (invalid UTF-8 replaced).
  const std::string text = nlohmann::json(std::string(message))
                               .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::string out = "{\"id\":";
  out.append(id_json).append(",\"ok\":false,\"error\":").append(text).append("}\n");
  return out;
}

std::string event_line(std::string_view event_json) {
  std::string out = "{\"event\":";
  out.append(event_json).append("}\n");
  return out;
}

Reply parse_reply(std::string_view line) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(line.begin(), line.end());
  } catch (const nlohmann::json::parse_error& e) {
    throw ProtocolError(std::string("daemon sent malformed JSON: ") + e.what());
  }
  if (!j.is_object()) throw ProtocolError("daemon sent a non-object line");
  Reply reply;
  if (const auto event = j.find("event"); event != j.end()) {
    reply.is_event = true;
    reply.ok = true;
    reply.result_json = event->dump();
    return reply;
  }
  const auto ok = j.find("ok");
  if (ok == j.end() || !ok->is_boolean()) throw ProtocolError("daemon reply without \"ok\": " + j.dump());
  reply.ok = ok->get<bool>();
  if (const auto id = j.find("id"); id != j.end()) reply.id_json = id->dump();
  if (reply.ok) {
    const auto result = j.find("result");
    reply.result_json = result == j.end() ? "null" : result->dump();
  } else {
    const auto error = j.find("error");
    reply.error = (error != j.end() && error->is_string()) ? error->get<std::string>() : j.dump();
  }
  return reply;
}

std::string request_line(long id, std::string_view cmd, std::string_view level) {
  nlohmann::json j{{"id", id}, {"cmd", std::string(cmd)}};
  if (!level.empty()) j["level"] = std::string(level);
  return j.dump() + "\n";
}

}  // namespace pelletcell::daemon
