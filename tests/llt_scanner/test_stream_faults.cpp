// Misbehaviour on either side of the profile stream: a client that stops reading, a client that
// sends garbage, a second client, a server that sends garbage.
#include <catch2/catch.hpp>

#include <random>

#include "hal/llt_scanner/profile_source.h"
#include "hal/llt_scanner/profile_stream.h"
#include "sim_hal/scanner_stream/profile_stream_server.h"
#include "tests/llt_scanner/stream_rig.h"

using namespace pelletcell;
using namespace pelletcell::scanner;
using pelletcell::sim::ProfileStreamServer;
using pelletcell::test::wait_until;

TEST_CASE("a client that stops reading makes the server drop frames, not grow", "[faults]") {
  constexpr std::size_t kCapacity = 32;
  ProfileStreamServer server("127.0.0.1", 0, ProfileTransferMode::full, kCapacity);
  server.start();
  test::RawClient reader(server.port(), 4096);  // small receive buffer, never read
  reader.send_text("START\n");
  REQUIRE(wait_until([&] { return server.streaming(); }));
  const Profile profile = test::synthetic_profile(1, 1280, 0);
  constexpr std::uint64_t kPublished = 3000;  // 3000 x 82 KB = 246 MB if nothing were dropped
  std::size_t most_queued = 0;
  for (std::uint64_t i = 0; i < kPublished; ++i) {
    server.publish(profile);
    most_queued = std::max(most_queued, server.queued());
  }
  CHECK(server.published() + server.dropped() == kPublished);
  CHECK(server.dropped() > kPublished / 2);
  CHECK(most_queued <= kCapacity);
  CHECK(server.sent() < kPublished / 2);
  server.stop();  // with a stuck client and a full queue
}

TEST_CASE("a slow source reader sees the server's drops as sequence gaps and lost profiles", "[faults]") {
  ProfileStreamServer server("127.0.0.1", 0, ProfileTransferMode::full, 4);
  server.start();
  auto source = make_profile_source(test::sim_settings(server.port()));
  source->activate();
  source->start_acquisition();
  REQUIRE(wait_until([&] { return server.streaming(); }));
  const Profile base = test::synthetic_profile(9, 1280, 0);
  // Bursts far faster than the link, each followed by a pause that lets the queue drain, so
  // drops happen inside the stream and not only at its end.
  for (std::uint32_t i = 0; i < 2000; ++i) {
    Profile profile = base;
    profile.stamp.counter = i;
    server.publish(profile);
    if (i % 100 == 99) REQUIRE(wait_until([&] { return server.queued() == 0; }));
  }
  REQUIRE(wait_until([&] { return source->status().profiles == server.sent(); }));
  const ScannerStatus status = source->status();
  CHECK(status.profiles + server.dropped() == 2000);
  // Each dropped frame is a sequence gap and, since every profile got a fresh counter, lost.
  // (The tail after the last delivered frame is invisible to the client.)
  INFO("dropped " << server.dropped() << " sent " << server.sent() << " gaps " << status.sequence_gaps << " lost " << status.lost << " profiles " << status.profiles);
  CHECK(status.sequence_gaps <= server.dropped());
  CHECK(status.lost == status.sequence_gaps);
  if (server.dropped() > 0) CHECK(status.sequence_gaps > 0);
}

TEST_CASE("garbage from a client is counted and that client dropped; the server keeps serving", "[faults]") {
  ProfileStreamServer server("127.0.0.1", 0);
  server.start();
  {
    test::RawClient garbage(server.port());
    garbage.send_text("HELLO\n");
    CHECK(garbage.closed_by_peer());
  }
  {
    test::RawClient endless(server.port());
    endless.send_text(std::string(1000, 'S'));  // a line that never ends
    CHECK(endless.closed_by_peer());
  }
  CHECK(server.bad_commands() == 2);
  auto source = make_profile_source(test::sim_settings(server.port()));
  source->activate();
  source->start_acquisition();
  REQUIRE(wait_until([&] { return server.streaming(); }));
  server.publish(test::synthetic_profile(1, 64, 1));
  CHECK(wait_until([&] { return source->status().profiles == 1; }));
}

TEST_CASE("a second client replaces the first", "[faults]") {
  ProfileStreamServer server("127.0.0.1", 0);
  server.start();
  test::RawClient first(server.port());
  first.send_text("START\n");
  REQUIRE(wait_until([&] { return server.streaming(); }));
  auto source = make_profile_source(test::sim_settings(server.port()));
  source->activate();
  REQUIRE(wait_until([&] { return server.clients_accepted() == 2; }));
  CHECK(first.closed_by_peer());
  CHECK_FALSE(server.streaming());  // the new client has not asked yet
  source->start_acquisition();
  REQUIRE(wait_until([&] { return server.streaming(); }));
  server.publish(test::synthetic_profile(1, 64, 1));
  CHECK(wait_until([&] { return source->status().profiles == 1; }));
}

TEST_CASE("a server sending garbage: bad frames counted, reconnect, never a crash", "[faults]") {
  test::RawServer liar;
  auto source = make_profile_source(test::sim_settings(liar.port()));
  source->activate();
  source->start_acquisition();
  std::mt19937 rng(99);
  const std::vector<std::uint8_t> good = encode_frame(test::synthetic_profile(5, 200, 5),
                                                      ProfileTransferMode::partial_xz, 0);
  constexpr int kConnections = 12;
  int served = 0;
  for (int round = 0; round < kConnections; ++round) {
    std::vector<std::uint8_t> bytes;
    if (round % 3 == 0) {  // pure noise
      bytes.resize(200 + rng() % 3000);
      for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
    } else {  // one good frame, then a mutated header (a stream that lost its framing)
      bytes = good;
      std::vector<std::uint8_t> bad = good;
      for (int f = 0; f < 3; ++f) bad[rng() % 16] = static_cast<std::uint8_t>(rng());
      if (std::equal(bad.begin(), bad.begin() + 16, good.begin())) bad[0] = 'X';
      bytes.insert(bytes.end(), bad.begin(), bad.end());
    }
    served += liar.serve_once(bytes) ? 1 : 0;
  }
  REQUIRE(served == kConnections);
  REQUIRE(wait_until([&] { return source->status().connects >= kConnections; }));
  const ScannerStatus status = source->status();
  CHECK(status.frames_bad >= kConnections / 3);
  CHECK(status.profiles >= 1);
  CHECK(status.profiles <= 2 * kConnections);
  // The last_error names either a bad frame or the closed link that followed it.
  CHECK_FALSE(status.last_error.empty());
  for (const Profile& profile : source->take_profiles()) {
    CHECK(test::same_content(profile, test::as_transmitted(test::synthetic_profile(5, 200, 5),
                                                           ProfileTransferMode::partial_xz)));
  }
}

TEST_CASE("a malformed profile is rejected by publish, not thrown into the capture thread", "[faults]") {
  ProfileStreamServer server("127.0.0.1", 0);
  server.start();
  auto source = make_profile_source(test::sim_settings(server.port()));
  source->activate();
  source->start_acquisition();
  REQUIRE(wait_until([&] { return server.streaming(); }));
  Profile uneven = test::synthetic_profile(1, 64, 1);
  uneven.z_raw.pop_back();
  Profile wide_counter = test::synthetic_profile(2, 64, 1u << 24);
  CHECK_NOTHROW(server.publish(uneven));
  CHECK_NOTHROW(server.publish(wide_counter));
  CHECK(server.rejected() == 2);
  server.publish(test::synthetic_profile(3, 64, 3));
  REQUIRE(wait_until([&] { return source->status().profiles == 1; }));
  CHECK(source->status().frames_bad == 0);
}
