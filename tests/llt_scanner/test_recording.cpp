// Recording files and the replay source: round trip, and truncated or garbage files refused with
// the byte offset.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "core/common/error.h"
#include "hal/llt_scanner/profile_recording.h"
#include "hal/llt_scanner/llt_profile_source.h"
#include "hal/llt_scanner/profile_source.h"
#include "hal/llt_scanner/profile_stream.h"
#include "hal/llt_scanner/socket_util.h"
#include "tests/llt_scanner/stream_rig.h"

using namespace pelletcell;
using namespace pelletcell::scanner;

namespace {

std::vector<Profile> recorded_sweep(std::size_t count, std::uint32_t first_counter) {
  std::vector<Profile> profiles;
  for (std::size_t i = 0; i < count; ++i) {
    Profile profile = test::synthetic_profile(static_cast<std::uint32_t>(100 + i), 200,
                                              (first_counter + static_cast<std::uint32_t>(i)) & 0xFFFFFF);
    profile.host_receive_ns = 5'000'000'000 + static_cast<std::int64_t>(i) * 2'000'000;
    profile.scaling.z_offset_mm = 175;
    profiles.push_back(profile);
  }
  return profiles;
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("pelletcell_" + std::to_string(::getpid()) + "_" + name)).string();
}

}  // namespace

TEST_CASE("a recording round trips profiles, receive times and scaling", "[recording]") {
  for (const auto mode : {ProfileTransferMode::full, ProfileTransferMode::partial_xz}) {
    const auto profiles = recorded_sweep(25, 16777210);  // crosses the counter wrap
    const std::string path = temp_path("roundtrip.pcpr");
    write_profile_recording(path, profiles, mode);
    const ProfileRecording read = read_profile_recording(path);
    std::filesystem::remove(path);
    CHECK(read.mode == mode);
    CHECK(read.scaling.z_offset_mm == 175);
    REQUIRE(read.profiles.size() == profiles.size());
    for (std::size_t i = 0; i < profiles.size(); ++i) {
      CHECK(test::same_content(read.profiles[i], test::as_transmitted(profiles[i], mode, profiles[i].scaling)));
      CHECK(read.profiles[i].host_receive_ns == profiles[i].host_receive_ns);
    }
  }
}

TEST_CASE("every truncation of a recording is refused with its byte offset", "[recording]") {
  const auto bytes = encode_profile_recording(recorded_sweep(3, 0), ProfileTransferMode::partial_xz);
  const std::size_t frame_bytes = 8 + kFrameHeaderBytes + profile_buffer_size(ProfileTransferMode::partial_xz, 200);
  REQUIRE(bytes.size() == kRecordingHeaderBytes + 3 * frame_bytes);
  for (std::size_t length = 0; length < bytes.size(); ++length) {
    const bool on_frame_boundary = length >= kRecordingHeaderBytes && (length - kRecordingHeaderBytes) % frame_bytes == 0;
    if (on_frame_boundary) {
      // A file cut between frames is a shorter valid recording.
      CHECK(parse_profile_recording(std::span(bytes).first(length)).profiles.size() ==
            (length - kRecordingHeaderBytes) / frame_bytes);
      continue;
    }
    CHECK_THROWS_WITH(parse_profile_recording(std::span(bytes).first(length)),
                      Catch::Contains("byte offset"));
  }
}

TEST_CASE("garbage recordings name what is wrong and where", "[recording]") {
  auto bytes = encode_profile_recording(recorded_sweep(2, 0), ProfileTransferMode::full);
  auto with = [&](std::size_t index, std::uint8_t value) {
    auto copy = bytes;
    copy[index] = value;
    return copy;
  };
  CHECK_THROWS_WITH(parse_profile_recording(with(0, 'X')), Catch::Contains("byte offset 0") && Catch::Contains("magic"));
  CHECK_THROWS_WITH(parse_profile_recording(with(4, 9)), Catch::Contains("byte offset 4") && Catch::Contains("version"));
  CHECK_THROWS_WITH(parse_profile_recording(with(6, 5)), Catch::Contains("byte offset 6") && Catch::Contains("mode"));
  // First frame header starts after the file header and its 8-byte receive time.
  const std::size_t frame_at = kRecordingHeaderBytes + 8;
  CHECK_THROWS_WITH(parse_profile_recording(with(frame_at, 'Q')),
                    Catch::Contains("byte offset " + std::to_string(frame_at)) && Catch::Contains("magic"));
  CHECK_THROWS_WITH(parse_profile_recording(with(frame_at + 6, 1)),
                    Catch::Contains("byte offset " + std::to_string(frame_at)));
  const std::string path = temp_path("garbage.pcpr");
  std::ofstream(path) << "this is not a recording at all, just text that is long enough to be read";
  CHECK_THROWS_WITH(read_profile_recording(path), Catch::Contains(path) && Catch::Contains("magic"));
  std::filesystem::remove(path);
  CHECK_THROWS_AS(read_profile_recording(temp_path("does_not_exist.pcpr")), FileFormatError);
}

TEST_CASE("the replay source hands over the recording on start_acquisition", "[replay]") {
  const auto profiles = recorded_sweep(40, 16777200);
  const std::string path = temp_path("replay.pcpr");
  write_profile_recording(path, profiles, ProfileTransferMode::partial_xz);
  ProfileSourceSettings settings;
  settings.driver = "replay";
  settings.replay_path = path;

  SECTION("recorded receive times") {
    auto source = make_profile_source(settings);
    CHECK(source->status().state == ScannerState::inactive);
    source->activate();
    CHECK(source->status().state == ScannerState::connected);
    CHECK(source->take_profiles().empty());
    source->start_acquisition();
    CHECK(source->status().state == ScannerState::acquiring);
    const auto got = source->take_profiles();
    REQUIRE(got.size() == profiles.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      CHECK(got[i].host_receive_ns == profiles[i].host_receive_ns);
      CHECK(test::same_content(got[i], test::as_transmitted(profiles[i], ProfileTransferMode::partial_xz,
                                                            profiles[i].scaling)));
    }
    CHECK(source->status().lost == 0);
    CHECK(source->status().profiles == 40);
    CHECK(source->take_profiles().empty());
  }
  SECTION("re-stamped from the start of acquisition, intervals kept") {
    settings.replay_restamp = true;
    auto source = make_profile_source(settings);
    source->activate();
    const std::int64_t before = monotonic_ns();
    source->start_acquisition();
    const std::int64_t after = monotonic_ns();
    const auto got = source->take_profiles();
    REQUIRE(got.size() == profiles.size());
    CHECK(got.front().host_receive_ns >= before);
    CHECK(got.front().host_receive_ns <= after);
    for (std::size_t i = 1; i < got.size(); ++i) {
      CHECK(got[i].host_receive_ns - got[i - 1].host_receive_ns ==
            profiles[i].host_receive_ns - profiles[i - 1].host_receive_ns);
    }
  }
  SECTION("bounded: beyond max_profiles profiles are dropped and counted") {
    settings.max_profiles = 15;
    auto source = make_profile_source(settings);
    source->activate();
    source->start_acquisition();
    CHECK(source->take_profiles().size() == 15);
    CHECK(source->status().dropped == 25);
    CHECK_THAT(source->status().last_error, Catch::Contains("buffer full"));
  }
  std::filesystem::remove(path);
}

TEST_CASE("the replay source refuses bad settings and bad files", "[replay]") {
  ProfileSourceSettings settings;
  settings.driver = "replay";
  CHECK_THROWS_AS(make_profile_source(settings), ConfigError);  // no path
  settings.replay_path = temp_path("truncated.pcpr");
  const auto bytes = encode_profile_recording(recorded_sweep(2, 0), ProfileTransferMode::full);
  std::ofstream(settings.replay_path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size() - 10));
  auto source = make_profile_source(settings);
  CHECK_THROWS_WITH(source->activate(), Catch::Contains("byte offset"));
  CHECK(source->status().state == ScannerState::faulted);
  CHECK_THAT(source->status().last_error, Catch::Contains("truncated"));
  std::filesystem::remove(settings.replay_path);
}

TEST_CASE("driver selection", "[source]") {
  ProfileSourceSettings settings;
  settings.driver = "llt";
  if (llt_driver_available()) {
    CHECK_THROWS_WITH(make_profile_source(settings), Catch::Contains("scanner.address is empty"));  // ConfigError
    CHECK_THROWS_AS(make_profile_source(settings), ConfigError);
  } else {
    CHECK_THROWS_AS(make_profile_source(settings), DeviceError);
    CHECK_THROWS_WITH(make_profile_source(settings), Catch::Contains("built without Aravis"));
  }
  settings.driver = "gige";
  CHECK_THROWS_AS(make_profile_source(settings), ConfigError);
  settings.driver = "sim";
  CHECK_THROWS_AS(make_profile_source(settings), ConfigError);  // no address
  ScannerSpec spec;
  const ProfileSourceSettings from_config = settings_from(spec);
  CHECK(from_config.driver == "sim");
  CHECK(from_config.address == "127.0.0.1");
  CHECK(from_config.port == 32001);
  auto sim = make_profile_source(from_config);
  CHECK(sim->status().state == ScannerState::inactive);
}
