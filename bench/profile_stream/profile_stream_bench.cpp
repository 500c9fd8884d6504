// Profile stream figures over loopback TCP, one process holding both ends (so the CPU figures
// include server, client and the encoding): (1) the bare codec, encode + decode in one thread,
// as the baseline; (2) unpaced: how many profiles/s the link carries; (3) paced at the scanner's
// rate: the share of one core the stream costs at that rate.
//   profile_stream_bench [--points N] [--rate HZ] [--seconds S]
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <thread>

#include "hal/llt_scanner/profile_source.h"
#include "hal/llt_scanner/profile_stream.h"
#include "sim_hal/scanner_stream/profile_stream_server.h"

using namespace pelletcell;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  std::size_t points = 1280;
  double rate_hz = 500;
  double seconds = 2;
};

double process_cpu_s() {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) * 1e-6;
}

double since_s(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

Profile sample_profile(std::size_t points) {
  std::mt19937 rng(5);
  Profile profile;
  profile.x_raw.resize(points);
  profile.z_raw.resize(points);
  for (std::size_t i = 0; i < points; ++i) {
    profile.x_raw[i] = static_cast<std::uint16_t>(20000 + 20 * i);
    profile.z_raw[i] = static_cast<std::uint16_t>(30000 + rng() % 2000);
  }
  return profile;
}

struct Row {
  double profiles_per_s = 0;
  double cpu_us_per_profile = 0;
  double core_share = 0;  // CPU seconds per wall second
  std::uint64_t delivered = 0, dropped = 0, lost = 0;
};

Row codec_only(ProfileTransferMode mode, const Profile& profile, std::size_t count) {
  const double cpu0 = process_cpu_s();
  const auto start = Clock::now();
  std::size_t checksum = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const auto frame = scanner::encode_frame(profile, mode, i);
    const auto header = scanner::parse_frame_header(frame);
    const Profile back = scanner::decode_frame_payload(
        header, std::span(frame).subspan(scanner::kFrameHeaderBytes));
    checksum += back.z_raw[i % back.size()];
  }
  Row row;
  const double wall = since_s(start);
  row.profiles_per_s = static_cast<double>(count) / wall;
  row.cpu_us_per_profile = (process_cpu_s() - cpu0) * 1e6 / static_cast<double>(count);
  row.core_share = (process_cpu_s() - cpu0) / wall;
  row.delivered = checksum > 0 ? count : 0;
  return row;
}

// Streams `count` profiles (or for `seconds` at `rate_hz` when paced) and counts what arrived.
Row streamed(ProfileTransferMode mode, const Profile& base, std::size_t count, double rate_hz) {
  sim::ProfileStreamServer server("127.0.0.1", 0, mode);
  server.start();
  scanner::ProfileSourceSettings settings;
  settings.address = "127.0.0.1";
  settings.port = server.port();
  settings.max_profiles = count + 16;
  auto source = scanner::make_profile_source(settings);
  source->activate();
  source->start_acquisition();
  while (!server.streaming()) std::this_thread::sleep_for(std::chrono::milliseconds(1));

  std::uint64_t delivered = 0;
  const double cpu0 = process_cpu_s();
  const auto start = Clock::now();
  Profile profile = base;
  for (std::size_t i = 0; i < count; ++i) {
    profile.stamp.counter = static_cast<std::uint32_t>(i) & 0xFFFFFF;
    if (rate_hz > 0) {
      std::this_thread::sleep_until(start + std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 * i / rate_hz)));
    } else {
      // Unpaced: keep the queue from overflowing so the figure is throughput, not drops.
      while (server.queued() > 128) std::this_thread::sleep_for(std::chrono::microseconds(20));
    }
    server.publish(profile);
    if (i % 256 == 0) delivered += source->take_profiles().size();
  }
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (source->status().profiles < count - server.dropped() && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  const double wall = since_s(start);
  const double cpu = process_cpu_s() - cpu0;
  delivered += source->take_profiles().size();
  Row row;
  row.delivered = delivered;
  row.dropped = server.dropped() + source->status().dropped;
  row.lost = source->status().lost;
  row.profiles_per_s = static_cast<double>(delivered) / wall;
  row.cpu_us_per_profile = cpu * 1e6 / static_cast<double>(delivered ? delivered : 1);
  row.core_share = cpu / wall;
  source->deactivate();
  server.stop();
  return row;
}

void print_row(const char* mode, const char* what, std::size_t frame_bytes, const Row& row) {
  std::printf("| %-10s | %-28s | %9zu | %12.0f | %10.1f | %9.1f %% | %9llu | %7llu | %5llu |\n", mode, what,
              frame_bytes, row.profiles_per_s, row.cpu_us_per_profile, 100 * row.core_share,
              static_cast<unsigned long long>(row.delivered), static_cast<unsigned long long>(row.dropped),
              static_cast<unsigned long long>(row.lost));
}

Options parse(int argc, char** argv) {
  Options options;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    const double value = std::atof(argv[i + 1]);
    if (flag == "--points" && value >= 4) options.points = static_cast<std::size_t>(value);
    else if (flag == "--rate" && value > 0) options.rate_hz = value;
    else if (flag == "--seconds" && value > 0) options.seconds = value;
    else {
      std::fprintf(stderr, "usage: profile_stream_bench [--points N] [--rate HZ] [--seconds S]\n");
      std::exit(2);
    }
  }
  if (argc % 2 == 0) {
    std::fprintf(stderr, "usage: profile_stream_bench [--points N] [--rate HZ] [--seconds S]\n");
    std::exit(2);
  }
  return options;
}

}  // namespace

int main(int argc, char** argv) {
  const Options options = parse(argc, argv);
  const Profile profile = sample_profile(options.points);
  std::printf("profile stream over loopback, %zu points, need %.0f profiles/s; CPU = whole process "
              "(server + client + encode), %u cores\n\n",
              options.points, options.rate_hz, std::thread::hardware_concurrency());
  std::printf("| mode       | run                          | frame B   | profiles/s   | CPU us/prof | core use  | delivered | dropped | lost  |\n");
  std::printf("|------------|------------------------------|-----------|--------------|-------------|-----------|-----------|---------|-------|\n");
  for (const auto mode : {ProfileTransferMode::partial_xz, ProfileTransferMode::full}) {
    const char* name = scanner::to_string(mode);
    const std::size_t frame_bytes = scanner::kFrameHeaderBytes + profile_buffer_size(mode, options.points);
    const std::size_t unpaced = mode == ProfileTransferMode::full ? 5000 : 20000;
    print_row(name, "baseline: codec only", frame_bytes, codec_only(mode, profile, unpaced));
    print_row(name, "stream, unpaced", frame_bytes, streamed(mode, profile, unpaced, 0));
    const auto paced = static_cast<std::size_t>(options.rate_hz * options.seconds);
    char label[64];
    std::snprintf(label, sizeof label, "stream, paced %.0f Hz", options.rate_hz);
    print_row(name, label, frame_bytes, streamed(mode, profile, paced, options.rate_hz));
  }
  return 0;
}
