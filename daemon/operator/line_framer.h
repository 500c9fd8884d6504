#pragma once
// Splits a byte stream into lines of at most max_line bytes (newline excluded). A longer line is
// reported once as oversized and the rest of it, up to its newline, is discarded, so one bad
// request costs one error reply and the connection stays usable. Pure; fuzzable.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace pelletcell::daemon {

struct FramedLine {
  bool oversized = false;
  std::string text;  // empty when oversized
};

class LineFramer {
 public:
  explicit LineFramer(std::size_t max_line = 64 * 1024) : max_line_(max_line) {}
  void feed(std::string_view bytes, std::vector<FramedLine>& out);
  std::size_t buffered() const { return buffer_.size(); }

 private:
  std::size_t max_line_;
  std::string buffer_;
  bool discarding_ = false;
};

}  // namespace pelletcell::daemon
