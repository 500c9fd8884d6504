// The camera frame: header bytes against the documented layout, a round trip, each bad field
// refused by name, and a randomized mutation loop (the fuzz target's rule as a unit test).
#include <catch2/catch.hpp>

#include <fstream>
#include <iterator>
#include <random>

#include "core/common/error.h"
#include "hal/camera/camera_stream.h"
#include "hal/camera/image_files.h"

using namespace pelletcell;
using namespace pelletcell::camera;
using Catch::Matchers::Contains;

namespace {

CameraFrame test_frame(int width, int height, std::uint64_t counter) {
  CameraFrame frame;
  frame.width = width;
  frame.height = height;
  for (int i = 0; i < width * height; ++i) frame.pixels.push_back(static_cast<std::uint8_t>(i * 7 + 3));
  frame.counter = counter;
  frame.capture_ns = 123'456'789'012;
  frame.exposure_us = 1500.5;
  return frame;
}

std::string protocol_error(const std::vector<std::uint8_t>& bytes) {
  try {
    parse_frame_header(bytes);
  } catch (const ProtocolError& e) {
    return e.what();
  }
  return "(parsed)";
}

}  // namespace

TEST_CASE("camera frame header bytes follow the documented little-endian layout", "[camera][wire]") {
  FrameHeader header;
  header.width = 1280;
  header.height = 1024;
  header.payload_bytes = 1280 * 1024;
  header.counter = 0x0102030405060708ull;
  header.capture_ns = 0x1112131415161718ll;
  header.exposure_ns = 2'000'000;
  const auto bytes = encode_frame_header(header);
  const std::vector<std::uint8_t> expected = {
      'P', 'C', 'C', 'F', 1, 0, 0, 0,  // magic, version 1, mono8
      0x00, 0x05, 0, 0,                // width 1280
      0x00, 0x04, 0, 0,                // height 1024
      0x00, 0x00, 0x14, 0,             // payload 1310720
      0, 0, 0, 0,                      // reserved
      8, 7, 6, 5, 4, 3, 2, 1,          // counter
      0x18, 0x17, 0x16, 0x15, 0x14, 0x13, 0x12, 0x11,
      0x80, 0x84, 0x1e, 0, 0, 0, 0, 0};  // 2 000 000 ns
  CHECK(std::vector<std::uint8_t>(bytes.begin(), bytes.end()) == expected);
  const FrameHeader parsed = parse_frame_header(bytes);
  CHECK(parsed.width == 1280);
  CHECK(parsed.height == 1024);
  CHECK(parsed.payload_bytes == 1280u * 1024u);
  CHECK(parsed.counter == header.counter);
  CHECK(parsed.capture_ns == header.capture_ns);
  CHECK(parsed.exposure_ns == 2'000'000u);
}

TEST_CASE("a frame round-trips pixels, counter, capture time and exposure", "[camera][wire]") {
  const CameraFrame frame = test_frame(17, 5, 42);
  const std::vector<std::uint8_t> bytes = encode_frame(frame);
  REQUIRE(bytes.size() == kFrameHeaderBytes + 17 * 5);
  const FrameHeader header = parse_frame_header(bytes);
  const CameraFrame back = decode_frame(header, std::span(bytes).subspan(kFrameHeaderBytes));
  CHECK(back.width == 17);
  CHECK(back.height == 5);
  CHECK(back.pixels == frame.pixels);
  CHECK(back.counter == 42);
  CHECK(back.capture_ns == frame.capture_ns);
  CHECK(back.exposure_us == Approx(1500.5));
  CHECK(back.at(3, 2) == frame.pixels[2 * 17 + 3]);
  CHECK_THROWS_AS(decode_frame(header, std::span(bytes).subspan(kFrameHeaderBytes + 1)), ProtocolError);
}

TEST_CASE("each malformed camera header field is refused by name", "[camera][wire]") {
  const std::vector<std::uint8_t> good = encode_frame(test_frame(4, 3, 1));
  const auto with = [&](std::size_t index, std::uint8_t value) {
    std::vector<std::uint8_t> bad = good;
    bad[index] = value;
    return protocol_error(bad);
  };
  CHECK_THAT(protocol_error({good.begin(), good.begin() + 47}), Contains("47 bytes"));
  CHECK_THAT(with(3, 'X'), Contains("magic"));
  CHECK_THAT(with(4, 2), Contains("version 2"));
  CHECK_THAT(with(6, 1), Contains("pixel format 1"));
  CHECK_THAT(with(8, 0), Contains("width 0"));
  CHECK_THAT(with(12, 0), Contains("height 0"));
  CHECK_THAT(with(16, 13), Contains("payload_bytes 13"));
  CHECK_THAT(with(20, 1), Contains("reserved"));
  std::vector<std::uint8_t> wide = good;
  wide[9] = 0x50;  // width 0x5004 = 20484 > 16384
  CHECK_THAT(protocol_error(wide), Contains("width 20484"));
  std::vector<std::uint8_t> huge = good;  // 16384 x 16384 is within each side but over the pixel cap
  huge[8] = 0, huge[9] = 0x40, huge[12] = 0, huge[13] = 0x40;
  CHECK_THAT(protocol_error(huge), Contains("more than"));
}

TEST_CASE("frames that cannot be sent are refused", "[camera][wire]") {
  CameraFrame empty;
  CHECK_THROWS_AS(encode_frame(empty), ProtocolError);
  CameraFrame short_pixels = test_frame(4, 3, 1);
  short_pixels.pixels.pop_back();
  CHECK_THROWS_WITH(encode_frame(short_pixels), Contains("11 pixels for 4 x 3"));
  CameraFrame negative = test_frame(4, 3, 1);
  negative.exposure_us = -1;
  CHECK_THROWS_AS(encode_frame(negative), ProtocolError);
}

TEST_CASE("random byte mutations of a frame parse or fail with ProtocolError, never more", "[camera][wire][fuzz]") {
  const std::vector<std::uint8_t> good = encode_frame(test_frame(8, 6, 77));
  std::mt19937 random(20261213);
  std::uniform_int_distribution<std::size_t> index(0, kFrameHeaderBytes - 1);
  std::uniform_int_distribution<int> byte(0, 255);
  int parsed = 0, refused = 0;
  for (int round = 0; round < 20000; ++round) {
    std::vector<std::uint8_t> bytes = good;
    const int flips = 1 + round % 4;
    for (int f = 0; f < flips; ++f) bytes[index(random)] = static_cast<std::uint8_t>(byte(random));
    bytes.resize(std::uniform_int_distribution<std::size_t>(0, bytes.size())(random));
    try {
      const FrameHeader header = parse_frame_header(bytes);
      ++parsed;
      REQUIRE(header.payload_bytes == header.width * header.height);
      REQUIRE(header.width >= 1);
      REQUIRE(header.height <= kMaxFrameSide);
      const auto payload = std::span(bytes).subspan(kFrameHeaderBytes);
      if (payload.size() == header.payload_bytes) {
        REQUIRE(decode_frame(header, payload).pixels.size() == header.payload_bytes);
      } else {
        REQUIRE_THROWS_AS(decode_frame(header, payload), ProtocolError);
      }
    } catch (const ProtocolError&) {
      ++refused;
    }
  }
  CHECK(parsed > 0);   // counter, time and exposure bytes may take any value
  CHECK(refused > 0);
}

TEST_CASE("client command lines", "[camera][wire]") {
  CHECK(parse_camera_command("GRAB") == CameraCommand::grab);
  CHECK(parse_camera_command("START\r") == CameraCommand::start);
  CHECK(parse_camera_command("STOP") == CameraCommand::stop);
  CHECK_FALSE(parse_camera_command("grab"));
  CHECK_FALSE(parse_camera_command("GRAB "));
  CHECK_FALSE(parse_camera_command(""));
}

TEST_CASE("the committed fuzz seeds parse (frame and PGM)", "[camera][wire][fuzz]") {
  const std::string corpus = std::string(PELLETCELL_SOURCE_DIR) + "/hal/camera/fuzz/corpus/";
  const auto seed = [&](const std::string& name) {
    std::ifstream in(corpus + name, std::ios::binary);
    REQUIRE(in.is_open());
    std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    REQUIRE(!bytes.empty());
    return std::vector<std::uint8_t>(bytes.begin() + 1, bytes.end());  // the first byte picks the parser
  };
  const std::vector<std::uint8_t> frame = seed("frame_4x3");
  const FrameHeader header = parse_frame_header(frame);
  CHECK(header.width == 4);
  CHECK(header.height == 3);
  CHECK(decode_frame(header, std::span(frame).subspan(kFrameHeaderBytes)).pixels.size() == 12);
  CHECK(parse_pgm(seed("pgm_3x2")).width == 3);
  CHECK(parse_pgm(seed("pgm_maxval15")).pixels.back() == 255);
}
