// Binary PGM by hand: the header grammar is small and the parser must be fuzzable (no OpenCV).
#include <algorithm>
#include <cctype>
#include <string>

#include "core/common/error.h"
#include "hal/camera/camera_stream.h"
#include "hal/camera/image_files.h"

namespace pelletcell::camera {
namespace {

// Reads the PGM header's whitespace-separated decimal fields, skipping '#' comments.
class PgmHeaderReader {
 public:
  PgmHeaderReader(std::span<const std::uint8_t> bytes, const std::string& source) : bytes_(bytes), source_(source) {}

  unsigned long number(const char* what) {
    skip_space_and_comments();
    unsigned long value = 0;
    std::size_t digits = 0;
    while (pos_ < bytes_.size() && std::isdigit(bytes_[pos_])) {
      value = value * 10 + static_cast<unsigned long>(bytes_[pos_] - '0');
      ++pos_;
      if (++digits > 6) fail(std::string(what) + " has too many digits");
    }
    if (digits == 0) fail(std::string("expected the ") + what);
    return value;
  }
  // Exactly one whitespace byte separates maxval from the pixels.
  std::size_t pixels_start() {
    if (pos_ >= bytes_.size() || !std::isspace(bytes_[pos_])) fail("no whitespace after maxval");
    return pos_ + 1;
  }
  [[noreturn]] void fail(const std::string& why) const { throw FileFormatError(source_ + ": PGM: " + why); }

 private:
  void skip_space_and_comments() {
    while (pos_ < bytes_.size()) {
      if (std::isspace(bytes_[pos_])) {
        ++pos_;
      } else if (bytes_[pos_] == '#') {
        while (pos_ < bytes_.size() && bytes_[pos_] != '\n') ++pos_;
      } else {
        return;
      }
    }
  }

  std::span<const std::uint8_t> bytes_;
  const std::string& source_;
  std::size_t pos_ = 2;  // after "P5"
};

}  // namespace

CameraFrame parse_pgm(std::span<const std::uint8_t> bytes, const std::string& source) {
  PgmHeaderReader reader(bytes, source);
  if (bytes.size() < 2 || bytes[0] != 'P' || bytes[1] != '5') reader.fail("not a binary PGM (no \"P5\")");
  const unsigned long width = reader.number("width");
  const unsigned long height = reader.number("height");
  const unsigned long maxval = reader.number("maxval");
  if (width == 0 || height == 0 || width > kMaxFrameSide || height > kMaxFrameSide ||
      width * height > kMaxFramePixels) {
    reader.fail("size " + std::to_string(width) + " x " + std::to_string(height) + " is outside 1.." +
                std::to_string(kMaxFrameSide) + " per side");
  }
  if (maxval == 0 || maxval > 255) reader.fail("maxval " + std::to_string(maxval) + " (only 8-bit, 1..255)");
  const std::size_t start = reader.pixels_start();
  const std::size_t count = static_cast<std::size_t>(width * height);
  if (bytes.size() - start < count) {
    reader.fail(std::to_string(bytes.size() - start) + " pixel bytes for " + std::to_string(width) + " x " +
                std::to_string(height));
  }
  CameraFrame frame;
  frame.width = static_cast<int>(width);
  frame.height = static_cast<int>(height);
  frame.pixels.assign(bytes.begin() + static_cast<std::ptrdiff_t>(start),
                      bytes.begin() + static_cast<std::ptrdiff_t>(start + count));
  if (maxval < 255) {
    for (std::uint8_t& p : frame.pixels) {
      p = static_cast<std::uint8_t>((std::min<unsigned long>(p, maxval) * 255 + maxval / 2) / maxval);
    }
  }
  return frame;
}

std::vector<std::uint8_t> encode_pgm(const CameraFrame& frame) {
  const std::string head = "P5\n" + std::to_string(frame.width) + " " + std::to_string(frame.height) + "\n255\n";
  std::vector<std::uint8_t> out(head.begin(), head.end());
  out.insert(out.end(), frame.pixels.begin(), frame.pixels.end());
  return out;
}

}  // namespace pelletcell::camera
