// The profile stream frame: header layout against the bytes the architecture doc specifies,
// payload round trip against the buffer codec, and a mutation loop over the header parser.
#include <catch2/catch.hpp>

#include <fstream>
#include <iterator>
#include <random>

#include "core/common/error.h"
#include "hal/llt_scanner/profile_recording.h"
#include "hal/llt_scanner/profile_stream.h"
#include "tests/llt_scanner/stream_rig.h"

using namespace pelletcell;
using namespace pelletcell::scanner;

TEST_CASE("frame header bytes follow the documented little-endian layout", "[wire]") {
  FrameHeader header;
  header.mode = ProfileTransferMode::partial_xz;
  header.points = 1280;
  header.payload_bytes = 1280 * 4;
  header.sequence = 0x0102030405060708ull;
  const auto bytes = encode_frame_header(header);
  const std::vector<std::uint8_t> expected = {'P', 'C', 'P', 'F', 1, 0, 1, 0,
                                              0x00, 0x05, 0, 0,       // 1280
                                              0x00, 0x14, 0, 0,       // 5120
                                              8, 7, 6, 5, 4, 3, 2, 1};
  CHECK(std::vector<std::uint8_t>(bytes.begin(), bytes.end()) == expected);
  const FrameHeader parsed = parse_frame_header(bytes);
  CHECK(parsed.mode == header.mode);
  CHECK(parsed.points == 1280);
  CHECK(parsed.payload_bytes == 5120);
  CHECK(parsed.sequence == header.sequence);
}

TEST_CASE("a frame carries the codec buffer of the profile in either mode", "[wire]") {
  for (const auto mode : {ProfileTransferMode::full, ProfileTransferMode::partial_xz}) {
    const Profile profile = test::synthetic_profile(7, 1280, 123456);
    const std::vector<std::uint8_t> frame = encode_frame(profile, mode, 42);
    REQUIRE(frame.size() == kFrameHeaderBytes + profile_buffer_size(mode, 1280));
    const FrameHeader header = parse_frame_header(frame);
    CHECK(header.mode == mode);
    CHECK(header.sequence == 42);
    const auto payload = std::span(frame).subspan(kFrameHeaderBytes);
    CHECK(std::vector<std::uint8_t>(payload.begin(), payload.end()) == encode_profile(profile, mode));
    ProfileScaling scaling;
    scaling.z_offset_mm = 100;
    const Profile decoded = decode_frame_payload(header, payload, scaling);
    CHECK(test::same_content(decoded, test::as_transmitted(profile, mode, scaling)));
    CHECK(decoded.scaling.z_offset_mm == 100);
    CHECK_THROWS_AS(decode_frame_payload(header, payload.first(payload.size() - 1)), ProtocolError);
  }
}

TEST_CASE("each malformed header field is refused by name", "[wire]") {
  const std::vector<std::uint8_t> good = encode_frame(test::synthetic_profile(1, 100, 5),
                                                      ProfileTransferMode::partial_xz, 9);
  auto refused = [&](std::size_t index, std::uint8_t value, const char* words) {
    std::vector<std::uint8_t> bad = good;
    bad[index] = value;
    CHECK_THROWS_WITH(parse_frame_header(bad), Catch::Contains(words));
  };
  refused(0, 'X', "magic");
  refused(4, 2, "version");
  refused(6, 7, "mode");
  refused(6, 0, "payload_bytes");  // full mode with an x/z payload size
  std::vector<std::uint8_t> zero_points = good;
  std::fill(zero_points.begin() + 8, zero_points.begin() + 12, 0);
  CHECK_THROWS_WITH(parse_frame_header(zero_points), Catch::Contains("points 0"));
  std::vector<std::uint8_t> huge = good;
  huge[11] = 0x7f;
  CHECK_THROWS_WITH(parse_frame_header(huge), Catch::Contains("points"));
  CHECK_THROWS_WITH(parse_frame_header(std::span(good).first(23)), Catch::Contains("23"));
  CHECK_THROWS_AS(encode_frame(test::synthetic_profile(1, kMaxFramePoints + 1, 0),
                               ProfileTransferMode::partial_xz, 0), ProtocolError);
}

TEST_CASE("mutated headers either parse consistently or throw ProtocolError", "[wire][fuzz]") {
  const std::vector<std::uint8_t> good = encode_frame(test::synthetic_profile(3, 640, 77),
                                                      ProfileTransferMode::full, 1);
  std::mt19937 rng(2024);
  int refused = 0, accepted = 0;
  for (int round = 0; round < 20000; ++round) {
    std::vector<std::uint8_t> bytes(good.begin(), good.begin() + kFrameHeaderBytes);
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f) bytes[rng() % bytes.size()] = static_cast<std::uint8_t>(rng());
    bytes.resize(rng() % 8 == 0 ? rng() % kFrameHeaderBytes : bytes.size());
    try {
      const FrameHeader header = parse_frame_header(bytes);
      // Whatever survives must describe a payload the codec can decode.
      REQUIRE(header.points >= 1);
      REQUIRE(header.points <= kMaxFramePoints);
      REQUIRE(header.payload_bytes == profile_buffer_size(header.mode, header.points));
      ++accepted;
    } catch (const ProtocolError&) {
      ++refused;
    }
  }
  CHECK(refused > 0);
  CHECK(accepted > 0);  // flips in the sequence field are harmless
}

TEST_CASE("profile counter gaps wrap at 24 bits", "[wire]") {
  CHECK(profiles_lost_between(5, 6) == 0);
  CHECK(profiles_lost_between(5, 9) == 3);
  CHECK(profiles_lost_between(16777215, 0) == 0);
  CHECK(profiles_lost_between(16777214, 1) == 2);
  CHECK(profiles_lost_between(10, 10) == 16777215);  // a repeated counter: a full wrap missed
}

TEST_CASE("client command lines", "[wire]") {
  CHECK(parse_stream_command("START") == StreamCommand::start);
  CHECK(parse_stream_command("STOP\r") == StreamCommand::stop);
  CHECK_FALSE(parse_stream_command("start").has_value());
  CHECK_FALSE(parse_stream_command("STARTX").has_value());
  CHECK_FALSE(parse_stream_command("").has_value());
  CHECK(transfer_mode_from_name("full") == ProfileTransferMode::full);
  CHECK_THROWS_AS(transfer_mode_from_name("xz"), ConfigError);
}

TEST_CASE("the fuzz seed corpus still parses as it was written", "[wire][fuzz]") {
  const std::string dir = PELLETCELL_SOURCE_DIR "/hal/llt_scanner/fuzz/corpus/";
  auto read = [&](const std::string& name) {
    std::ifstream in(dir + name, std::ios::binary);
    REQUIRE(in);
    std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return std::vector<std::uint8_t>(bytes.begin() + 1, bytes.end());  // byte 0 picks the parser
  };
  const auto frames = read("frames_partial_xz.bin");
  const FrameHeader first = parse_frame_header(frames);
  CHECK(first.points == 16);
  const auto second_at = kFrameHeaderBytes + first.payload_bytes;
  const Profile second = decode_frame_payload(
      parse_frame_header(std::span(frames).subspan(second_at)),
      std::span(frames).subspan(second_at + kFrameHeaderBytes));
  CHECK(second.stamp.counter == 8);
  CHECK(parse_frame_header(read("frame_full.bin")).mode == ProfileTransferMode::full);
  const auto recording = parse_profile_recording(read("recording_partial_xz.bin"));
  REQUIRE(recording.profiles.size() == 2);
  CHECK(recording.profiles[1].host_receive_ns - recording.profiles[0].host_receive_ns == 2'000'000);
  CHECK_THROWS_AS(parse_profile_recording(read("garbage.bin")), FileFormatError);
}
