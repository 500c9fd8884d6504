// The sim profile source against a real ProfileStreamServer on loopback TCP: content, stamps,
// START/STOP, counters, server restart.
#include <catch2/catch.hpp>

#include "core/common/error.h"
#include "hal/llt_scanner/profile_source.h"
#include "hal/llt_scanner/socket_util.h"
#include "sim_hal/scanner_stream/profile_stream_server.h"
#include "tests/llt_scanner/stream_rig.h"

using namespace pelletcell;
using namespace pelletcell::scanner;
using pelletcell::sim::ProfileStreamServer;
using pelletcell::test::wait_until;

namespace {

struct Link {
  explicit Link(ProfileTransferMode mode = ProfileTransferMode::partial_xz, std::size_t queue = 256)
      : server("127.0.0.1", 0, mode, queue) {
    server.start();
    source = make_profile_source(test::sim_settings(server.port()));
    source->activate();
    REQUIRE(wait_for_state(*source, ScannerState::connected, 5000));
  }
  void start() {
    source->start_acquisition();
    REQUIRE(wait_until([&] { return server.streaming(); }));
    REQUIRE(source->status().state == ScannerState::acquiring);
  }
  // Takes profiles until `count` have arrived (bounded wait).
  std::vector<Profile> take(std::size_t count) {
    std::vector<Profile> all;
    wait_until([&] {
      for (auto& profile : source->take_profiles()) all.push_back(std::move(profile));
      return all.size() >= count;
    });
    return all;
  }
  ProfileStreamServer server;
  std::unique_ptr<ProfileSource> source;
};

}  // namespace

TEST_CASE("published profiles arrive bit-identical, in order, stamped on receipt", "[stream]") {
  for (const auto mode : {ProfileTransferMode::partial_xz, ProfileTransferMode::full}) {
    Link link(mode);
    CHECK(link.server.mode() == mode);
    link.start();
    std::vector<Profile> sent;
    const std::int64_t before = monotonic_ns();
    for (std::uint32_t i = 0; i < 200; ++i) {
      sent.push_back(test::synthetic_profile(i, 1280, 1000 + i));
      link.server.publish(sent.back());
      if (i % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(3));
    }
    const auto got = link.take(sent.size());
    const std::int64_t after = monotonic_ns();
    REQUIRE(got.size() == sent.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      INFO("profile " << i);
      CHECK(test::same_content(got[i], test::as_transmitted(sent[i], mode)));
      CHECK(got[i].host_receive_ns >= before);
      CHECK(got[i].host_receive_ns <= after);
      if (i > 0) CHECK(got[i].host_receive_ns >= got[i - 1].host_receive_ns);
    }
    // The pauses put later profiles into later reads: the stamps really advance.
    CHECK(got.back().host_receive_ns > got.front().host_receive_ns);
    const ScannerStatus status = link.source->status();
    CHECK(status.profiles == 200);
    CHECK(status.lost == 0);
    CHECK(status.frames_bad == 0);
    CHECK(status.sequence_gaps == 0);
    CHECK(link.server.published() == 200);
    CHECK(link.server.dropped() == 0);
  }
}

TEST_CASE("START and STOP switch the stream; profiles outside acquisition are not kept", "[stream]") {
  Link link;
  CHECK_FALSE(link.server.streaming());
  link.server.publish(test::synthetic_profile(1, 100, 1));  // nobody asked: not sent
  CHECK(link.server.published() == 0);
  link.start();
  link.server.publish(test::synthetic_profile(2, 100, 2));
  CHECK(link.take(1).size() == 1);
  link.source->stop_acquisition();
  REQUIRE(wait_until([&] { return !link.server.streaming(); }));
  CHECK(link.source->status().state == ScannerState::connected);
  link.server.publish(test::synthetic_profile(3, 100, 3));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  CHECK(link.source->take_profiles().empty());
  link.start();
  link.server.publish(test::synthetic_profile(4, 100, 4));
  const auto again = link.take(1);
  REQUIRE(again.size() == 1);
  CHECK(again[0].stamp.counter == 4);
  CHECK(link.source->status().lost == 0);  // a new acquisition does not count the pause as loss
}

TEST_CASE("counter gaps are counted as lost, across the 24-bit wrap", "[stream]") {
  Link link;
  link.start();
  for (const std::uint32_t counter : {16777213u, 16777214u, 16777215u, 0u, 1u, 5u, 6u, 10u}) {
    link.server.publish(test::synthetic_profile(counter, 64, counter));
  }
  CHECK(link.take(8).size() == 8);
  CHECK(link.source->status().lost == 3 + 3);
}

TEST_CASE("the source keeps at most max_profiles; the rest are dropped and named", "[stream]") {
  ProfileStreamServer server("127.0.0.1", 0);
  server.start();
  auto settings = test::sim_settings(server.port());
  settings.max_profiles = 10;
  auto source = make_profile_source(settings);
  source->activate();
  source->start_acquisition();
  REQUIRE(wait_until([&] { return server.streaming(); }));
  for (std::uint32_t i = 0; i < 50; ++i) server.publish(test::synthetic_profile(i, 64, i));
  REQUIRE(wait_until([&] { return source->status().profiles + source->status().dropped == 50; }));
  const ScannerStatus status = source->status();
  CHECK(status.profiles == 10);
  CHECK(status.dropped == 40);
  CHECK(status.buffered == 10);
  CHECK_THAT(status.last_error, Catch::Contains("buffer full"));
  const auto kept = source->take_profiles();
  REQUIRE(kept.size() == 10);
  CHECK(kept.back().stamp.counter == 9);  // the oldest are kept, newer ones dropped
}

TEST_CASE("after a server restart the source reconnects and streams again", "[stream]") {
  auto server = std::make_unique<ProfileStreamServer>("127.0.0.1", 0);
  server->start();
  const std::uint16_t port = server->port();
  auto source = make_profile_source(test::sim_settings(port));
  source->activate();
  source->start_acquisition();
  REQUIRE(wait_until([&] { return server->streaming(); }));
  server->publish(test::synthetic_profile(1, 64, 1));
  REQUIRE(wait_until([&] { return source->status().profiles == 1; }));

  server->stop();
  REQUIRE(wait_for_state(*source, ScannerState::reconnecting, 5000));
  CHECK_THAT(source->status().last_error, Catch::Contains("127.0.0.1:" + std::to_string(port)));

  server = std::make_unique<ProfileStreamServer>("127.0.0.1", port);
  server->start();
  // Acquisition was still wanted: the source sends START again by itself.
  REQUIRE(wait_until([&] { return server->streaming(); }));
  CHECK(source->status().connects == 2);
  server->publish(test::synthetic_profile(2, 64, 2));
  REQUIRE(wait_until([&] { return source->status().profiles == 2; }));
  CHECK(source->status().state == ScannerState::acquiring);
  const auto profiles = source->take_profiles();
  REQUIRE(profiles.size() == 2);
  CHECK(profiles[1].stamp.counter == 2);
}

TEST_CASE("no server: the source keeps retrying with the cause named", "[stream]") {
  std::uint16_t free_port = 0;
  {
    ProfileStreamServer probe("127.0.0.1", 0);
    probe.start();
    free_port = probe.port();
  }
  auto source = make_profile_source(test::sim_settings(free_port));
  source->activate();
  REQUIRE(wait_for_state(*source, ScannerState::reconnecting, 5000));
  CHECK_THAT(source->status().last_error, Catch::Contains("refused"));
  source->deactivate();
  CHECK(source->status().state == ScannerState::inactive);
  CHECK_THROWS_AS(source->configure(test::sim_settings(0)), ConfigError);
}
