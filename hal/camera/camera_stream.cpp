// The camera stream wire format (camera_stream.h): little-endian header fields, checked one by
// one so that a corrupt header names the field that is wrong.
#include "hal/camera/camera_stream.h"

#include <cmath>
#include <cstring>
#include <string>

#include "core/common/error.h"

namespace pelletcell::camera {
namespace {

template <typename T>
void put_le(std::uint8_t* out, T value) {
  for (std::size_t i = 0; i < sizeof(T); ++i) out[i] = static_cast<std::uint8_t>(static_cast<std::uint64_t>(value) >> (8 * i));
}

template <typename T>
T get_le(const std::uint8_t* in) {
  std::uint64_t value = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) value |= static_cast<std::uint64_t>(in[i]) << (8 * i);
  return static_cast<T>(value);
}

[[noreturn]] void bad(const std::string& why) { throw ProtocolError("camera frame header: " + why); }

void check_size(std::uint32_t width, std::uint32_t height, const char* what) {
  if (width == 0 || width > kMaxFrameSide) {
    throw ProtocolError(std::string(what) + ": width " + std::to_string(width) + " is not in [1, " +
                        std::to_string(kMaxFrameSide) + "]");
  }
  if (height == 0 || height > kMaxFrameSide) {
    throw ProtocolError(std::string(what) + ": height " + std::to_string(height) + " is not in [1, " +
                        std::to_string(kMaxFrameSide) + "]");
  }
  if (static_cast<std::uint64_t>(width) * height > kMaxFramePixels) {
    throw ProtocolError(std::string(what) + ": " + std::to_string(width) + " x " + std::to_string(height) +
                        " is more than " + std::to_string(kMaxFramePixels) + " pixels");
  }
}

}  // namespace

std::array<std::uint8_t, kFrameHeaderBytes> encode_frame_header(const FrameHeader& header) {
  std::array<std::uint8_t, kFrameHeaderBytes> out{};
  std::memcpy(out.data(), kFrameMagic.data(), kFrameMagic.size());
  put_le<std::uint16_t>(out.data() + 4, kFrameVersion);
  put_le<std::uint16_t>(out.data() + 6, kPixelFormatMono8);
  put_le<std::uint32_t>(out.data() + 8, header.width);
  put_le<std::uint32_t>(out.data() + 12, header.height);
  put_le<std::uint32_t>(out.data() + 16, header.payload_bytes);
  put_le<std::uint32_t>(out.data() + 20, 0);
  put_le<std::uint64_t>(out.data() + 24, header.counter);
  put_le<std::uint64_t>(out.data() + 32, static_cast<std::uint64_t>(header.capture_ns));
  put_le<std::uint64_t>(out.data() + 40, header.exposure_ns);
  return out;
}

std::vector<std::uint8_t> encode_frame(const CameraFrame& frame) {
  if (frame.width <= 0 || frame.height <= 0) throw ProtocolError("camera frame: empty image");
  const auto width = static_cast<std::uint32_t>(frame.width);
  const auto height = static_cast<std::uint32_t>(frame.height);
  check_size(width, height, "camera frame");
  if (frame.pixels.size() != static_cast<std::size_t>(width) * height) {
    throw ProtocolError("camera frame: " + std::to_string(frame.pixels.size()) + " pixels for " +
                        std::to_string(width) + " x " + std::to_string(height));
  }
  if (!(frame.exposure_us >= 0) || !std::isfinite(frame.exposure_us)) throw ProtocolError("camera frame: bad exposure");
  FrameHeader header;
  header.width = width;
  header.height = height;
  header.payload_bytes = width * height;
  header.counter = frame.counter;
  header.capture_ns = frame.capture_ns;
  header.exposure_ns = static_cast<std::uint64_t>(std::llround(frame.exposure_us * 1000.0));
  const auto head = encode_frame_header(header);
  std::vector<std::uint8_t> out(head.size() + frame.pixels.size());
  std::memcpy(out.data(), head.data(), head.size());
  std::memcpy(out.data() + head.size(), frame.pixels.data(), frame.pixels.size());
  return out;
}

FrameHeader parse_frame_header(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kFrameHeaderBytes) {
    bad(std::to_string(bytes.size()) + " bytes, a header has " + std::to_string(kFrameHeaderBytes));
  }
  const std::uint8_t* p = bytes.data();
  if (std::memcmp(p, kFrameMagic.data(), kFrameMagic.size()) != 0) bad("magic is not \"PCCF\"");
  if (const auto version = get_le<std::uint16_t>(p + 4); version != kFrameVersion) {
    bad("version " + std::to_string(version) + " (this build reads " + std::to_string(kFrameVersion) + ")");
  }
  if (const auto format = get_le<std::uint16_t>(p + 6); format != kPixelFormatMono8) {
    bad("pixel format " + std::to_string(format) + " (only 0, mono8)");
  }
  FrameHeader header;
  header.width = get_le<std::uint32_t>(p + 8);
  header.height = get_le<std::uint32_t>(p + 12);
  check_size(header.width, header.height, "camera frame header");
  header.payload_bytes = get_le<std::uint32_t>(p + 16);
  if (header.payload_bytes != header.width * header.height) {
    bad("payload_bytes " + std::to_string(header.payload_bytes) + " is not width * height (" +
        std::to_string(header.width * header.height) + ")");
  }
  if (const auto reserved = get_le<std::uint32_t>(p + 20); reserved != 0) {
    bad("reserved field is " + std::to_string(reserved) + ", not 0");
  }
  header.counter = get_le<std::uint64_t>(p + 24);
  header.capture_ns = static_cast<std::int64_t>(get_le<std::uint64_t>(p + 32));
  header.exposure_ns = get_le<std::uint64_t>(p + 40);
  return header;
}

CameraFrame decode_frame(const FrameHeader& header, std::span<const std::uint8_t> payload) {
  if (payload.size() != header.payload_bytes) {
    throw ProtocolError("camera frame: payload of " + std::to_string(payload.size()) + " bytes, the header says " +
                        std::to_string(header.payload_bytes));
  }
  CameraFrame frame;
  frame.width = static_cast<int>(header.width);
  frame.height = static_cast<int>(header.height);
  frame.pixels.assign(payload.begin(), payload.end());
  frame.counter = header.counter;
  frame.capture_ns = header.capture_ns;
  frame.exposure_us = static_cast<double>(header.exposure_ns) / 1000.0;
  return frame;
}

std::optional<CameraCommand> parse_camera_command(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (line == "GRAB") return CameraCommand::grab;
  if (line == "START") return CameraCommand::start;
  if (line == "STOP") return CameraCommand::stop;
  return std::nullopt;
}

}  // namespace pelletcell::camera
