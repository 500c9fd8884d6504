#pragma once
// Profile recording files for the "replay" source and `pelletctl scan-record`.
//
// Layout (little-endian): file header = magic "PCPR" | u16 version (1) | u16 mode (0 full,
// 1 partial_xz) | f64 x_scale_mm | f64 x_offset_mm | f64 z_scale_mm | f64 z_offset_mm |
// u16 raw_center | u16 reserved (0) | u32 reserved (0)   (48 bytes), then per profile:
// i64 host_receive_ns + one wire frame (hal/llt_scanner/profile_stream.h) in the file's mode.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/scan/profile.h"
#include "core/scan/profile_codec.h"

namespace pelletcell::scanner {

inline constexpr std::size_t kRecordingHeaderBytes = 48;
inline constexpr std::uint16_t kRecordingVersion = 1;

struct ProfileRecording {
  ProfileTransferMode mode = ProfileTransferMode::partial_xz;
  ProfileScaling scaling;
  std::vector<Profile> profiles;  // decoded, with their recorded host_receive_ns
};

// Pure: the bytes of a recording (scaling taken from the first profile, default when empty).
std::vector<std::uint8_t> encode_profile_recording(const std::vector<Profile>& profiles,
                                                   ProfileTransferMode mode);
// Pure: FileFormatError naming the byte offset for truncated or malformed content.
ProfileRecording parse_profile_recording(std::span<const std::uint8_t> bytes);

// Files; FileFormatError naming the path (and the offset for content errors).
void write_profile_recording(const std::string& path, const std::vector<Profile>& profiles,
                             ProfileTransferMode mode);
ProfileRecording read_profile_recording(const std::string& path);

}  // namespace pelletcell::scanner
