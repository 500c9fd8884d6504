#include "daemon/operator/line_framer.h"

namespace pelletcell::daemon {

void LineFramer::feed(std::string_view bytes, std::vector<FramedLine>& out) {
  while (!bytes.empty()) {
    const auto newline = bytes.find('\n');
    const std::string_view piece = bytes.substr(0, newline);
    if (discarding_) {
      if (newline == std::string_view::npos) return;
      discarding_ = false;
    } else if (buffer_.size() + piece.size() > max_line_) {
      buffer_.clear();
      out.push_back({true, {}});
      if (newline == std::string_view::npos) {
        discarding_ = true;
        return;
      }
    } else {
      buffer_.append(piece);
      if (newline == std::string_view::npos) return;
      if (!buffer_.empty() && buffer_.back() == '\r') buffer_.pop_back();
      out.push_back({false, std::move(buffer_)});
      buffer_.clear();
    }
    bytes.remove_prefix(newline + 1);
  }
}

}  // namespace pelletcell::daemon
