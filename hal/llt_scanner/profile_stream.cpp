#include "hal/llt_scanner/profile_stream.h"

#include <algorithm>
#include <cstring>
#include <string>

#include "core/common/error.h"
#include "core/config/cell_config.h"

namespace pelletcell::scanner {
namespace {

void put_u16(std::uint8_t* out, std::uint16_t value) {
  out[0] = static_cast<std::uint8_t>(value);
  out[1] = static_cast<std::uint8_t>(value >> 8);
}

void put_u32(std::uint8_t* out, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) out[i] = static_cast<std::uint8_t>(value >> (8 * i));
}

void put_u64(std::uint8_t* out, std::uint64_t value) {
  for (int i = 0; i < 8; ++i) out[i] = static_cast<std::uint8_t>(value >> (8 * i));
}

std::uint16_t get_u16(const std::uint8_t* in) {
  return static_cast<std::uint16_t>(in[0] | (in[1] << 8));
}

std::uint32_t get_u32(const std::uint8_t* in) {
  std::uint32_t value = 0;
  for (int i = 3; i >= 0; --i) value = (value << 8) | in[i];
  return value;
}

std::uint64_t get_u64(const std::uint8_t* in) {
  std::uint64_t value = 0;
  for (int i = 7; i >= 0; --i) value = (value << 8) | in[i];
  return value;
}

ProfileTransferMode mode_from_code(std::uint16_t code) {
  switch (code) {
    case 0: return ProfileTransferMode::full;
    case 1: return ProfileTransferMode::partial_xz;
    default:
      throw ProtocolError("profile frame: unknown mode " + std::to_string(code) +
                          " (0 full, 1 partial_xz)");
  }
}

}  // namespace

std::uint16_t wire_mode_code(ProfileTransferMode mode) {
  return mode == ProfileTransferMode::full ? 0 : 1;
}

ProfileTransferMode transfer_mode_from_name(std::string_view name) {
  if (name == "full") return ProfileTransferMode::full;
  if (name == "partial_xz") return ProfileTransferMode::partial_xz;
  throw ConfigError("profile transfer mode '" + std::string(name) +
                    "' is not one of: full, partial_xz");
}

const char* to_string(ProfileTransferMode mode) {
  return mode == ProfileTransferMode::full ? "full" : "partial_xz";
}

std::array<std::uint8_t, kFrameHeaderBytes> encode_frame_header(const FrameHeader& header) {
  std::array<std::uint8_t, kFrameHeaderBytes> out{};
  std::copy(kFrameMagic.begin(), kFrameMagic.end(), out.begin());
  put_u16(&out[4], kFrameVersion);
  put_u16(&out[6], wire_mode_code(header.mode));
  put_u32(&out[8], header.points);
  put_u32(&out[12], header.payload_bytes);
  put_u64(&out[16], header.sequence);
  return out;
}

std::vector<std::uint8_t> encode_frame(const Profile& profile, ProfileTransferMode mode,
                                       std::uint64_t sequence) {
  if (profile.size() > kMaxFramePoints) {
    throw ProtocolError("profile frame: " + std::to_string(profile.size()) +
                        " points exceed the limit of " + std::to_string(kMaxFramePoints));
  }
  const std::vector<std::uint8_t> payload = encode_profile(profile, mode);
  FrameHeader header;
  header.mode = mode;
  header.points = static_cast<std::uint32_t>(profile.size());
  header.payload_bytes = static_cast<std::uint32_t>(payload.size());
  header.sequence = sequence;
  const auto head = encode_frame_header(header);
  std::vector<std::uint8_t> frame(head.size() + payload.size());
  std::memcpy(frame.data(), head.data(), head.size());
  std::memcpy(frame.data() + head.size(), payload.data(), payload.size());
  return frame;
}

FrameHeader parse_frame_header(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < kFrameHeaderBytes) {
    throw ProtocolError("profile frame: header needs " + std::to_string(kFrameHeaderBytes) +
                        " bytes, got " + std::to_string(bytes.size()));
  }
  if (!std::equal(kFrameMagic.begin(), kFrameMagic.end(), bytes.begin())) {
    throw ProtocolError("profile frame: bad magic (expected \"PCPF\")");
  }
  const std::uint16_t version = get_u16(&bytes[4]);
  if (version != kFrameVersion) {
    throw ProtocolError("profile frame: unsupported version " + std::to_string(version) +
                        " (expected " + std::to_string(kFrameVersion) + ")");
  }
  FrameHeader header;
  header.mode = mode_from_code(get_u16(&bytes[6]));
  header.points = get_u32(&bytes[8]);
  header.payload_bytes = get_u32(&bytes[12]);
  header.sequence = get_u64(&bytes[16]);
  if (header.points == 0 || header.points > kMaxFramePoints) {
    throw ProtocolError("profile frame: points " + std::to_string(header.points) +
                        " outside 1.." + std::to_string(kMaxFramePoints));
  }
  // profile_buffer_size also refuses point counts too small for the timestamp block.
  const std::size_t expected = profile_buffer_size(header.mode, header.points);
  if (header.payload_bytes != expected) {
    throw ProtocolError("profile frame: payload_bytes " + std::to_string(header.payload_bytes) +
                        " does not match " + std::to_string(header.points) + " points of " +
                        to_string(header.mode) + " (" + std::to_string(expected) + ")");
  }
  return header;
}

Profile decode_frame_payload(const FrameHeader& header, std::span<const std::uint8_t> payload,
                             const ProfileScaling& scaling) {
  if (payload.size() != header.payload_bytes) {
    throw ProtocolError("profile frame: payload has " + std::to_string(payload.size()) +
                        " bytes, header says " + std::to_string(header.payload_bytes));
  }
  return decode_profile(payload, header.mode, header.points, scaling);
}

std::uint32_t profiles_lost_between(std::uint32_t previous, std::uint32_t current) {
  return (current - previous - 1u) & (kProfileCounterModulus - 1u);
}

std::optional<StreamCommand> parse_stream_command(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (line == "START") return StreamCommand::start;
  if (line == "STOP") return StreamCommand::stop;
  return std::nullopt;
}

}  // namespace pelletcell::scanner
