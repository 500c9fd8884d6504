#pragma once
// The operator protocol's messages as pure functions (fuzzable): one JSON object per line.
// Request {"id":7,"cmd":"status"} -> {"id":7,"ok":true,"result":{...}} or
// {"id":7,"ok":false,"error":"..."}; after "events": {"event":{...}} lines.
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace pelletcell::daemon {

// Every command the socket knows, in the order the error message lists them.
std::span<const std::string_view> known_commands();
bool is_known_command(std::string_view cmd);

struct Request {
  std::string id_json;  // the request's id, re-serialised (number or string)
  std::string cmd;
  std::string level;    // log_level only: trace debug info warn error critical off
};

// Either a request or why the line is not one (id_json is the id if it could be read, else "null").
struct ParsedRequest {
  std::optional<Request> request;
  std::string error;
  std::string id_json = "null";
};

ParsedRequest parse_request(std::string_view line);

// result_json must be one JSON value (text); the functions add the trailing newline.
std::string reply_ok(std::string_view id_json, std::string_view result_json);
std::string reply_error(std::string_view id_json, std::string_view message);
std::string event_line(std::string_view event_json);

// The client side: a reply or an event line taken apart.
struct Reply {
  bool is_event = false;       // an {"event":...} line
  bool ok = false;
  std::string id_json = "null";
  std::string result_json;     // the result (or the event) as JSON text
  std::string error;
};
// Throws ProtocolError when the line is not a reply or event of this protocol.
Reply parse_reply(std::string_view line);

// A request line as the client sends it (with the newline).
std::string request_line(long id, std::string_view cmd, std::string_view level = {});

}  // namespace pelletcell::daemon
