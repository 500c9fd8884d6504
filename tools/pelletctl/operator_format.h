#pragma once
// Human-readable forms of the operator socket's results for `pelletctl status|stats|tubes|...`
// (the --json form prints the result itself). Pure: JSON text in, text out.
#include <string>
#include <string_view>

namespace pelletcell::cli {

// The reply's result of `cmd`, for a person; ends with a newline.
std::string format_result(std::string_view cmd, const std::string& result_json);
// One event of the `events` stream as one line (with the newline).
std::string format_event(const std::string& event_json);

}  // namespace pelletcell::cli
