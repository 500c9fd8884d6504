#pragma once
// The profile stream wire format between pelletcell-sim (sim_hal/scanner_stream) and the "sim"
// profile source (hal/llt_scanner). Pure functions, no I/O, so the parsers can be fuzzed.
//
// TCP, server -> client: frames. frame = 24-byte little-endian header + payload, where
//   header  = magic "PCPF" | u16 version (1) | u16 mode (0 full, 1 partial_xz) |
//             u32 points | u32 payload_bytes | u64 sequence
//   payload = the core/scan/profile_codec buffer (big-endian words, timestamp block included).
// `sequence` counts the frames the server was asked to publish, so a gap means the server dropped
// frames for a slow client; the profile counter inside the payload counts sensor profiles.
// Client -> server: text lines "START\n" and "STOP\n".
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "core/scan/profile.h"
#include "core/scan/profile_codec.h"

namespace pelletcell::scanner {

inline constexpr std::array<std::uint8_t, 4> kFrameMagic{'P', 'C', 'P', 'F'};
inline constexpr std::uint16_t kFrameVersion = 1;
inline constexpr std::size_t kFrameHeaderBytes = 24;
// scanCONTROL sensors deliver at most 2048 points; anything above is a corrupt header.
inline constexpr std::uint32_t kMaxFramePoints = 4096;
inline constexpr std::size_t kMaxFramePayloadBytes = kMaxFramePoints * kFullProfileBytesPerPoint;
inline constexpr std::uint32_t kProfileCounterModulus = 1u << 24;  // the 24-bit sensor counter

inline constexpr std::string_view kStartCommand = "START\n";
inline constexpr std::string_view kStopCommand = "STOP\n";
inline constexpr std::size_t kMaxCommandLineBytes = 64;

struct FrameHeader {
  ProfileTransferMode mode = ProfileTransferMode::partial_xz;
  std::uint32_t points = 0;
  std::uint32_t payload_bytes = 0;
  std::uint64_t sequence = 0;
};

std::uint16_t wire_mode_code(ProfileTransferMode mode);
// "full" | "partial_xz" -> mode; ConfigError naming the text otherwise.
ProfileTransferMode transfer_mode_from_name(std::string_view name);
const char* to_string(ProfileTransferMode mode);

std::array<std::uint8_t, kFrameHeaderBytes> encode_frame_header(const FrameHeader& header);

// Header + encode_profile(profile, mode). ProtocolError if the profile cannot be encoded
// (x/z length mismatch, too few points, more than kMaxFramePoints).
std::vector<std::uint8_t> encode_frame(const Profile& profile, ProfileTransferMode mode,
                                       std::uint64_t sequence);

// Parses the first kFrameHeaderBytes of `bytes` (more may follow). ProtocolError naming the
// field for: too few bytes, wrong magic, unknown version or mode, points == 0 or above
// kMaxFramePoints, payload_bytes != profile_buffer_size(mode, points).
FrameHeader parse_frame_header(std::span<const std::uint8_t> bytes);

// The payload that follows `header`; ProtocolError if its size differs from the header's.
Profile decode_frame_payload(const FrameHeader& header, std::span<const std::uint8_t> payload,
                             const ProfileScaling& scaling = {});

// Delivered profiles between the sensor counters `previous` and `current` (24-bit wrap):
// 0 when current follows previous directly.
std::uint32_t profiles_lost_between(std::uint32_t previous, std::uint32_t current);

enum class StreamCommand { start, stop };
// One client line without its '\n' ("START", "STOP"; a trailing '\r' is tolerated);
// nullopt for anything else.
std::optional<StreamCommand> parse_stream_command(std::string_view line);

}  // namespace pelletcell::scanner
