// libFuzzer target for the profile stream and recording parsers: any bytes in, a value or a
// ProtocolError / FileFormatError out, never a crash or out-of-bounds read. The first byte picks
// the parser. A frame that parses is re-encoded and must parse back to the same content.
// Build: cmake --build B --target fuzz_profile_stream (clang).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "core/common/error.h"
#include "hal/llt_scanner/profile_recording.h"
#include "hal/llt_scanner/profile_stream.h"

using namespace pelletcell;

namespace {

// Reads frames back to back, as the sim source's receive loop does.
void frames(std::span<const std::uint8_t> bytes) {
  while (bytes.size() >= scanner::kFrameHeaderBytes) {
    const scanner::FrameHeader header = scanner::parse_frame_header(bytes);
    if (bytes.size() < scanner::kFrameHeaderBytes + header.payload_bytes) return;
    const Profile profile =
        scanner::decode_frame_payload(header, bytes.subspan(scanner::kFrameHeaderBytes, header.payload_bytes));
    const auto again = scanner::encode_frame(profile, header.mode, header.sequence);
    const auto round = scanner::parse_frame_header(again);
    const Profile back = scanner::decode_frame_payload(round, std::span(again).subspan(scanner::kFrameHeaderBytes));
    if (back.z_raw != profile.z_raw || back.stamp.counter != profile.stamp.counter) std::abort();
    bytes = bytes.subspan(scanner::kFrameHeaderBytes + header.payload_bytes);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::span<const std::uint8_t> bytes(data + 1, size - 1);
  try {
    if (data[0] & 1) {
      frames(bytes);
    } else {
      scanner::parse_profile_recording(bytes);
    }
  } catch (const ProtocolError&) {
  } catch (const FileFormatError&) {
  }
  return 0;
}
