// The "sim" camera source against the real CameraStreamServer over loopback: frames arrive with
// the renderer's pixels and a rising counter; a stopped server gives DeviceError within the
// timeout and a restarted one is reconnected; a server that never answers times out; a bad
// header is refused with its field; streaming clients get frames at the rate; a bad command
// drops the client. Waits are bounded; nothing asserts a speed.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <thread>

#include "core/common/error.h"
#include "core/config/config_loader.h"
#include "hal/camera/camera_source.h"
#include "hal/camera/camera_stream.h"
#include "sim_hal/camera/camera_renderer.h"
#include "sim_hal/camera/camera_stream_server.h"

using namespace pelletcell;
using namespace pelletcell::sim;
using Catch::Matchers::Contains;

namespace {

const CellConfig& cell() {
  static const CellConfig config = load_cell_config(std::string(PELLETCELL_SOURCE_DIR) + "/config/sim-cell.yaml");
  return config;
}

CameraScene one_pellet_scene() {
  CameraScene scene;
  Cylinder c;
  c.center_mm = {500, 10, cell().bin.floor_z_mm + 8};
  scene.world.pellets = {c};
  scene.world.bin = cell().bin;
  return scene;
}

struct Rig {
  CameraRenderer renderer{camera_model_from(cell().camera)};
  CameraScene scene = one_pellet_scene();
  std::unique_ptr<CameraStreamServer> server;

  explicit Rig(std::uint16_t port = 0, double rate_hz = 20) { restart(port, rate_hz); }
  void restart(std::uint16_t port, double rate_hz = 20) {
    server = std::make_unique<CameraStreamServer>("127.0.0.1", port, rate_hz, [this] { return renderer.render(scene); });
    server->start();
  }
};

std::unique_ptr<camera::CameraSource> client_for(std::uint16_t port, double timeout_ms = 1000) {
  camera::CameraSourceSettings s;
  s.driver = "sim";
  s.address = "127.0.0.1";
  s.port = port;
  s.timeout_ms = timeout_ms;
  return camera::make_camera_source(s);
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// A listening socket on an ephemeral loopback port that this test drives by hand.
struct RawListener {
  int fd = -1;
  std::uint16_t port = 0;
  RawListener() {
    fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
    REQUIRE(::listen(fd, 4) == 0);
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    port = ntohs(a.sin_port);
  }
  ~RawListener() { ::close(fd); }
  int accept_one() const {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 3000) != 1) return -1;
    return ::accept(fd, nullptr, nullptr);
  }
};

int connect_raw(std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(port);
  REQUIRE(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
  return fd;
}

// Reads exactly n bytes within 3 s; fewer when the peer closes or nothing comes.
std::vector<std::uint8_t> read_exactly(int fd, std::size_t n) {
  std::vector<std::uint8_t> bytes(n);
  std::size_t filled = 0;
  pollfd p{fd, POLLIN, 0};
  while (filled < n && ::poll(&p, 1, 3000) == 1) {
    const ssize_t got = ::recv(fd, bytes.data() + filled, n - filled, 0);
    if (got <= 0) break;
    filled += static_cast<std::size_t>(got);
  }
  bytes.resize(filled);
  return bytes;
}

}  // namespace

TEST_CASE("sim camera: frames arrive with the rendered pixels and a rising counter", "[camera][loopback]") {
  Rig rig;
  auto source = client_for(rig.server->port());
  source->activate();
  CHECK(source->status().state == camera::CameraState::connected);
  const camera::CameraFrame first = source->grab(2000);
  const camera::CameraFrame second = source->grab(2000);
  CHECK(first.width == cell().camera.width_px);
  CHECK(first.height == cell().camera.height_px);
  CHECK(first.pixels == rig.renderer.render(rig.scene).pixels);
  CHECK(first.exposure_us == cell().camera.exposure_us);
  CHECK(second.counter == first.counter + 1);
  CHECK(second.capture_ns > first.capture_ns);
  CHECK(second.host_receive_ns > first.host_receive_ns);
  CHECK(first.host_receive_ns >= first.capture_ns);  // one machine, one monotonic clock
  const camera::CameraStatus status = source->status();
  CHECK(status.frames == 2);
  CHECK(status.connects == 1);
  CHECK(rig.server->frames_sent() == 2);
}

TEST_CASE("sim camera: server stopped -> DeviceError within the timeout; restarted -> reconnect", "[camera][loopback]") {
  Rig rig;
  const std::uint16_t port = rig.server->port();
  auto source = client_for(port, 500);
  source->activate();
  source->grab(500);

  rig.server->stop();
  const auto t0 = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH(source->grab(500), Contains("camera 127.0.0.1:" + std::to_string(port)));
  CHECK(ms_since(t0) < 500 + 1000);
  CHECK(source->status().state == camera::CameraState::disconnected);
  CHECK_THROWS_AS(source->grab(500), DeviceError);  // refused while down
  CHECK_THAT(source->status().last_error, Contains("camera 127.0.0.1:"));

  rig.restart(port);
  const camera::CameraFrame after = source->grab(2000);
  CHECK(after.width == cell().camera.width_px);
  CHECK(source->status().state == camera::CameraState::connected);
  CHECK(source->status().connects == 2);
  CHECK(source->status().frames == 2);
}

TEST_CASE("sim camera: a link kept across a server restart is replaced without a failed grab", "[camera][loopback]") {
  Rig rig;
  const std::uint16_t port = rig.server->port();
  auto source = client_for(port);
  source->activate();
  source->grab(2000);
  rig.server->stop();
  rig.restart(port);
  CHECK(source->grab(2000).counter == 1);  // the new server's first frame
  CHECK(source->status().connects == 2);
}

TEST_CASE("sim camera: a server that never answers gives a timeout, not a hang", "[camera][loopback]") {
  RawListener silent;  // accepts (the kernel does) and never sends
  auto source = client_for(silent.port, 300);
  source->activate();
  const auto t0 = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH(source->grab(300), Contains("no frame within the timeout"));
  CHECK(ms_since(t0) < 300 + 1000);
  CHECK(source->status().timeouts == 1);
}

TEST_CASE("sim camera: a bad frame header is refused by field and the link dropped", "[camera][loopback]") {
  RawListener fake;
  auto source = client_for(fake.port, 2000);
  std::thread server([&] {
    const int fd = fake.accept_one();
    if (fd < 0) return;
    read_exactly(fd, camera::kGrabCommand.size());
    camera::FrameHeader header;
    header.width = 4;
    header.height = 4;
    header.payload_bytes = 15;  // not width * height
    const auto bytes = camera::encode_frame_header(header);
    ::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    pollfd p{fd, POLLIN, 0};
    ::poll(&p, 1, 3000);  // until the client drops the link
    ::close(fd);
  });
  source->activate();
  CHECK_THROWS_WITH(source->grab(2000), Contains("payload_bytes 15"));
  server.join();
  CHECK(source->status().frames_bad == 1);
  CHECK(source->status().state == camera::CameraState::disconnected);
}

TEST_CASE("sim camera: deactivate from another thread ends a grab in progress", "[camera][loopback]") {
  RawListener silent;
  auto source = client_for(silent.port, 10000);
  source->activate();
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    source->deactivate();
  });
  const auto t0 = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH(source->grab(10000), Contains("deactivated"));
  CHECK(ms_since(t0) < 5000);
  stopper.join();
  CHECK(source->status().state == camera::CameraState::inactive);
  CHECK_THROWS_WITH(source->grab(100), Contains("not active"));
}

TEST_CASE("camera server: START streams frames with rising counters until STOP", "[camera][loopback]") {
  Rig rig(0, 20);
  const int fd = connect_raw(rig.server->port());
  REQUIRE(::send(fd, "START\n", 6, 0) == 6);
  const std::size_t frame_bytes = camera::kFrameHeaderBytes + static_cast<std::size_t>(cell().camera.width_px) *
                                                                   static_cast<std::size_t>(cell().camera.height_px);
  std::vector<std::uint64_t> counters;
  for (int i = 0; i < 3; ++i) {
    const std::vector<std::uint8_t> bytes = read_exactly(fd, frame_bytes);
    REQUIRE(bytes.size() == frame_bytes);
    counters.push_back(camera::parse_frame_header(bytes).counter);
  }
  CHECK(counters[1] > counters[0]);
  CHECK(counters[2] > counters[1]);
  CHECK(rig.server->streaming());
  REQUIRE(::send(fd, "STOP\n", 5, 0) == 5);
  for (int i = 0; i < 200 && rig.server->streaming(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  CHECK_FALSE(rig.server->streaming());
  ::close(fd);
}

TEST_CASE("camera server: a bad command drops that client only", "[camera][loopback]") {
  Rig rig;
  auto good = client_for(rig.server->port());
  good->activate();
  const int bad = connect_raw(rig.server->port());
  REQUIRE(::send(bad, "SNAP\n", 5, 0) == 5);
  CHECK(read_exactly(bad, 1).empty());  // closed by the server
  ::close(bad);
  CHECK(rig.server->bad_commands() == 1);
  CHECK(rig.server->clients_dropped() >= 1);
  CHECK(good->grab(2000).width == cell().camera.width_px);
}

TEST_CASE("camera server: a port in use is a DeviceError naming it", "[camera][loopback]") {
  Rig rig;
  CameraStreamServer second("127.0.0.1", rig.server->port(), 5, [] { return camera::CameraFrame{}; });
  CHECK_THROWS_WITH(second.start(), Contains("cannot listen on 127.0.0.1:" + std::to_string(rig.server->port())));
}
