#include "hal/llt_scanner/profile_recording.h"

#include <bit>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

#include "core/common/error.h"
#include "hal/llt_scanner/profile_stream.h"

namespace pelletcell::scanner {
namespace {

constexpr std::array<std::uint8_t, 4> kRecordingMagic{'P', 'C', 'P', 'R'};
constexpr std::size_t kStampBytes = 8;

void append_le(std::vector<std::uint8_t>& out, std::uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
}

void append_f64(std::vector<std::uint8_t>& out, double value) {
  append_le(out, std::bit_cast<std::uint64_t>(value), 8);
}

// Reads little-endian fields from a byte span; every shortfall names the offset.
class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  std::size_t offset() const { return offset_; }
  std::size_t remaining() const { return bytes_.size() - offset_; }

  std::uint64_t le(int width, const char* what) {
    need(static_cast<std::size_t>(width), what);
    std::uint64_t value = 0;
    for (int i = width - 1; i >= 0; --i) value = (value << 8) | bytes_[offset_ + static_cast<std::size_t>(i)];
    offset_ += static_cast<std::size_t>(width);
    return value;
  }
  double f64(const char* what) { return std::bit_cast<double>(le(8, what)); }
  std::span<const std::uint8_t> take(std::size_t count, const char* what) {
    need(count, what);
    auto out = bytes_.subspan(offset_, count);
    offset_ += count;
    return out;
  }

 private:
  void need(std::size_t count, const char* what) const {
    if (remaining() < count) {
      throw FileFormatError("profile recording truncated at byte offset " +
                            std::to_string(offset_) + ": " + what + " needs " +
                            std::to_string(count) + " bytes, " + std::to_string(remaining()) +
                            " left");
    }
  }
  std::span<const std::uint8_t> bytes_;
  std::size_t offset_ = 0;
};

FileFormatError bad_at(std::size_t offset, const std::string& what) {
  return FileFormatError("profile recording: byte offset " + std::to_string(offset) + ": " + what);
}

ProfileTransferMode mode_from_code(std::uint16_t code, std::size_t offset) {
  if (code == 0) return ProfileTransferMode::full;
  if (code == 1) return ProfileTransferMode::partial_xz;
  throw bad_at(offset, "unknown mode " + std::to_string(code) + " (0 full, 1 partial_xz)");
}

}  // namespace

std::vector<std::uint8_t> encode_profile_recording(const std::vector<Profile>& profiles,
                                                   ProfileTransferMode mode) {
  const ProfileScaling scaling = profiles.empty() ? ProfileScaling{} : profiles.front().scaling;
  std::vector<std::uint8_t> out(kRecordingMagic.begin(), kRecordingMagic.end());
  append_le(out, kRecordingVersion, 2);
  append_le(out, wire_mode_code(mode), 2);
  append_f64(out, scaling.x_scale_mm);
  append_f64(out, scaling.x_offset_mm);
  append_f64(out, scaling.z_scale_mm);
  append_f64(out, scaling.z_offset_mm);
  append_le(out, scaling.raw_center, 2);
  append_le(out, 0, 2);
  append_le(out, 0, 4);
  std::uint64_t sequence = 0;
  for (const Profile& profile : profiles) {
    append_le(out, static_cast<std::uint64_t>(profile.host_receive_ns), 8);
    const std::vector<std::uint8_t> frame = encode_frame(profile, mode, sequence++);
    out.insert(out.end(), frame.begin(), frame.end());
  }
  return out;
}

ProfileRecording parse_profile_recording(std::span<const std::uint8_t> bytes) {
  Reader in(bytes);
  const auto magic = in.take(kRecordingMagic.size(), "magic");
  if (!std::equal(magic.begin(), magic.end(), kRecordingMagic.begin())) {
    throw bad_at(0, "bad magic (expected \"PCPR\"): not a profile recording");
  }
  const std::size_t version_offset = in.offset();
  const auto version = static_cast<std::uint16_t>(in.le(2, "version"));
  if (version != kRecordingVersion) {
    throw bad_at(version_offset, "unsupported version " + std::to_string(version));
  }
  const std::size_t mode_offset = in.offset();
  ProfileRecording recording;
  recording.mode = mode_from_code(static_cast<std::uint16_t>(in.le(2, "mode")), mode_offset);
  recording.scaling.x_scale_mm = in.f64("x_scale_mm");
  recording.scaling.x_offset_mm = in.f64("x_offset_mm");
  recording.scaling.z_scale_mm = in.f64("z_scale_mm");
  recording.scaling.z_offset_mm = in.f64("z_offset_mm");
  recording.scaling.raw_center = static_cast<std::uint16_t>(in.le(2, "raw_center"));
  in.le(2, "reserved");
  in.le(4, "reserved");
  while (in.remaining() > 0) {
    const auto stamp = static_cast<std::int64_t>(in.le(kStampBytes, "host_receive_ns"));
    const std::size_t frame_offset = in.offset();
    const auto head = in.take(kFrameHeaderBytes, "frame header");
    FrameHeader header;
    try {
      header = parse_frame_header(head);
    } catch (const ProtocolError& e) {
      throw bad_at(frame_offset, e.what());
    }
    if (header.mode != recording.mode) {
      throw bad_at(frame_offset, std::string("frame mode ") + to_string(header.mode) +
                                     " differs from the file's " + to_string(recording.mode));
    }
    const auto payload = in.take(header.payload_bytes, "frame payload");
    Profile profile;
    try {
      profile = decode_frame_payload(header, payload, recording.scaling);
    } catch (const ProtocolError& e) {
      throw bad_at(frame_offset, e.what());
    }
    profile.host_receive_ns = stamp;
    recording.profiles.push_back(std::move(profile));
  }
  return recording;
}

void write_profile_recording(const std::string& path, const std::vector<Profile>& profiles,
                             ProfileTransferMode mode) {
  const std::vector<std::uint8_t> bytes = encode_profile_recording(profiles, mode);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw FileFormatError("cannot write profile recording " + path + ": " + std::strerror(errno));
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw FileFormatError("writing profile recording " + path + " failed");
}

ProfileRecording read_profile_recording(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileFormatError("cannot read profile recording " + path + ": " + std::strerror(errno));
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  try {
    return parse_profile_recording(bytes);
  } catch (const FileFormatError& e) {
    throw FileFormatError(path + ": " + e.what());
  }
}

}  // namespace pelletcell::scanner
