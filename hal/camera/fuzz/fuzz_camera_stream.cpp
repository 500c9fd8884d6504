// libFuzzer target for the camera frame and PGM parsers: any bytes in, a value or a
// ProtocolError / FileFormatError out, never a crash or out-of-bounds read. The first byte picks
// the parser. A frame that parses is re-encoded and must parse back to the same content.
// Build: cmake --build B --target fuzz_camera_stream (clang).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "core/common/error.h"
#include "hal/camera/camera_stream.h"
#include "hal/camera/image_files.h"

using namespace pelletcell;

namespace {

// Reads frames back to back, as the sim source would on a streaming link.
void frames(std::span<const std::uint8_t> bytes) {
  while (bytes.size() >= camera::kFrameHeaderBytes) {
    const camera::FrameHeader header = camera::parse_frame_header(bytes);
    if (bytes.size() < camera::kFrameHeaderBytes + header.payload_bytes) return;
    const camera::CameraFrame frame =
        camera::decode_frame(header, bytes.subspan(camera::kFrameHeaderBytes, header.payload_bytes));
    const auto again = camera::encode_frame(frame);
    const auto round = camera::parse_frame_header(again);
    const camera::CameraFrame back = camera::decode_frame(round, std::span(again).subspan(camera::kFrameHeaderBytes));
    if (back.pixels != frame.pixels || back.counter != frame.counter || back.capture_ns != frame.capture_ns) std::abort();
    bytes = bytes.subspan(camera::kFrameHeaderBytes + header.payload_bytes);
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
      const camera::CameraFrame image = camera::parse_pgm(bytes);
      if (camera::parse_pgm(camera::encode_pgm(image)).pixels != image.pixels) std::abort();
    }
  } catch (const ProtocolError&) {
  } catch (const FileFormatError&) {
  }
  return 0;
}
