#pragma once
// The camera stream wire format between pelletcell-sim (sim_hal/camera) and the "sim" camera
// source. Pure functions, no I/O, so the parsers can be fuzzed (hal/camera/fuzz).
//
// TCP, server -> client: frames. frame = 48-byte little-endian header + payload, where
//   header  = magic "PCCF" | u16 version (1) | u16 pixel format (0: mono8) | u32 width |
//             u32 height | u32 payload_bytes (= width * height) | u32 reserved (0) |
//             u64 counter | i64 capture_ns | u64 exposure_ns
//   payload = the pixels, row-major, one byte each.
// Client -> server: text lines "GRAB\n" (one frame now), "START\n" / "STOP\n" (frames at the
// server's rate until STOP). See docs/camera.md.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "hal/camera/camera_frame.h"

namespace pelletcell::camera {

inline constexpr std::array<std::uint8_t, 4> kFrameMagic{'P', 'C', 'C', 'F'};
inline constexpr std::uint16_t kFrameVersion = 1;
inline constexpr std::uint16_t kPixelFormatMono8 = 0;
inline constexpr std::size_t kFrameHeaderBytes = 48;
// GigE cameras of this class stay below 25 Mpx; larger sizes are a corrupt header.
inline constexpr std::uint32_t kMaxFrameSide = 16384;
inline constexpr std::uint32_t kMaxFramePixels = 32u * 1024u * 1024u;

inline constexpr std::string_view kGrabCommand = "GRAB\n";
inline constexpr std::string_view kStartCommand = "START\n";
inline constexpr std::string_view kStopCommand = "STOP\n";
inline constexpr std::size_t kMaxCommandLineBytes = 64;

struct FrameHeader {
  std::uint32_t width = 0, height = 0;
  std::uint32_t payload_bytes = 0;
  std::uint64_t counter = 0;
  std::int64_t capture_ns = 0;
  std::uint64_t exposure_ns = 0;
};

std::array<std::uint8_t, kFrameHeaderBytes> encode_frame_header(const FrameHeader& header);

// Header + pixels. ProtocolError if the frame cannot be sent (size out of the limits, pixel
// count not width * height, negative exposure).
std::vector<std::uint8_t> encode_frame(const CameraFrame& frame);

// Parses the first kFrameHeaderBytes of `bytes` (more may follow). ProtocolError naming the
// field for: too few bytes, wrong magic, unknown version or pixel format, width or height 0 or
// above kMaxFrameSide, more than kMaxFramePixels, payload_bytes != width * height, reserved != 0.
FrameHeader parse_frame_header(std::span<const std::uint8_t> bytes);

// The frame for `header` and its payload (host_receive_ns left 0); ProtocolError if the payload
// size differs from the header's.
CameraFrame decode_frame(const FrameHeader& header, std::span<const std::uint8_t> payload);

enum class CameraCommand { grab, start, stop };
// One client line without its '\n' ("GRAB", "START", "STOP"; a trailing '\r' is tolerated);
// nullopt for anything else.
std::optional<CameraCommand> parse_camera_command(std::string_view line);

}  // namespace pelletcell::camera
