// pelletctl camera-grab [--config cell.yaml] [--address ADDR:PORT] --out frame.png|frame.pgm
//                       [--timeout-ms MS] [--json]
// Grabs one frame from the cell's camera source (camera.driver; --address forces the "sim"
// stream at ADDR:PORT) and writes it as PNG or PGM. Prints size, counter, exposure, grey
// range and the grab time. Unreachable camera / no frame: exit 1; bad config or file: 3.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

#include "core/common/error.h"
#include "core/config/config_loader.h"
#include "hal/camera/camera_source.h"
#include "hal/camera/image_files.h"
#include "tools/pelletctl/args.h"
#include "tools/pelletctl/command.h"

namespace pelletcell::cli {
namespace {

void apply_address(const std::string& endpoint, camera::CameraSourceSettings& settings) {
  const auto colon = endpoint.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == endpoint.size()) {
    throw UsageError("--address: expected ADDR:PORT, got '" + endpoint + "'");
  }
  const long port = parse_int(endpoint.substr(colon + 1), "--address port");
  if (port < 1 || port > 65535) throw UsageError("--address: port " + std::to_string(port) + " is not in [1, 65535]");
  settings.driver = "sim";
  settings.address = endpoint.substr(0, colon);
  settings.port = static_cast<std::uint16_t>(port);
}

void print(const camera::CameraFrame& frame, const std::string& out, const std::string& device, double grab_ms,
           bool json) {
  const auto [lo, hi] = std::minmax_element(frame.pixels.begin(), frame.pixels.end());
  double sum = 0;
  for (std::uint8_t p : frame.pixels) sum += p;
  const double mean = frame.pixels.empty() ? 0 : sum / static_cast<double>(frame.pixels.size());
  char line[768];
  if (json) {
    std::snprintf(line, sizeof line,
                  "{\"path\":\"%s\",\"device\":\"%s\",\"width\":%d,\"height\":%d,\"counter\":%llu,\"exposure_us\":%.1f,"
                  "\"grey_min\":%d,\"grey_max\":%d,\"grey_mean\":%.2f,\"grab_ms\":%.1f}\n",
                  out.c_str(), device.c_str(), frame.width, frame.height, static_cast<unsigned long long>(frame.counter),
                  frame.exposure_us, *lo, *hi, mean, grab_ms);
  } else {
    std::snprintf(line, sizeof line, "%s: %d x %d from %s, frame %llu, exposure %.1f us, grey %d..%d (mean %.1f), %.1f ms\n",
                  out.c_str(), frame.width, frame.height, device.c_str(), static_cast<unsigned long long>(frame.counter),
                  frame.exposure_us, *lo, *hi, mean, grab_ms);
  }
  std::cout << line;
}

int run(std::span<const std::string> raw) {
  const Args args(raw, {"--config", "--address", "--out", "--timeout-ms"}, {"--json"});
  if (!args.positional().empty()) throw UsageError("unexpected argument '" + args.positional().front() + "'");
  const std::string out = args.require("--out");
  const CellConfig config = load_cell_config(args.get("--config").value_or(default_config_path()));
  camera::CameraSourceSettings settings = camera::settings_from(config.camera);
  if (const auto endpoint = args.get("--address")) apply_address(*endpoint, settings);
  const double timeout_ms = args.get_positive("--timeout-ms", settings.timeout_ms, "number of ms");
  settings.timeout_ms = timeout_ms;
  const std::string device = camera::device_name(settings);
  const std::unique_ptr<camera::CameraSource> source = camera::make_camera_source(settings);  // ConfigError -> 3
  const auto t0 = std::chrono::steady_clock::now();
  source->activate();
  const camera::CameraFrame frame = source->grab(timeout_ms);  // DeviceError -> exit 1 (main)
  const double grab_ms = ms_since(t0);
  source->deactivate();
  camera::write_image_file(out, frame);  // FileFormatError -> exit 3 (main)
  print(frame, out, device, grab_ms, args.has("--json"));
  return kExitOk;
}

const CommandRegistration registration{
    "camera-grab", "grab one camera frame (sim stream, replay) into a PNG or PGM file", &run};

}  // namespace
}  // namespace pelletcell::cli
