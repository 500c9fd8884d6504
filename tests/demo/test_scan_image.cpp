// The scan picture decoded again: its size follows the bin, the height map shows the pellets
// above the floor, and each detection's outline is drawn where the pellet really is, in the
// colour of its role in the plan.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/cloud/cloud_io.h"
#include "core/common/error.h"
#include "core/detection/common/synthetic_pile.h"
#include "daemon/artifacts/scan_files.h"
#include "daemon/artifacts/scan_image.h"

using namespace pelletcell;
using namespace pelletcell::artifacts;

namespace {

BinSpec test_bin() {
  BinSpec bin;
  bin.x_min_mm = 440, bin.x_max_mm = 560, bin.y_min_mm = -40, bin.y_max_mm = 40;
  bin.floor_z_mm = 100, bin.wall_height_mm = 60;
  return bin;
}

Cylinder pellet_at(double x, double y, double z, Eigen::Vector3d axis) {
  Cylinder c;
  c.center_mm = {x, y, z};
  c.axis = axis.normalized();
  c.radius_mm = 6, c.length_mm = 16;
  return c;
}

struct Scene {
  std::vector<Cylinder> truth;
  PointCloud cloud;
  std::vector<Detection> detections;
  PickPlan plan;
};

// A standing pellet (in the batch), a lying one (not pickable) and a tilted one (pickable later).
Scene three_pellets() {
  Scene s;
  s.truth = {pellet_at(470, -15, 108, Eigen::Vector3d::UnitZ()), pellet_at(520, 15, 106, Eigen::Vector3d::UnitX()),
             pellet_at(530, -20, 109, Eigen::Vector3d(0, 1, 1))};
  SyntheticPileParams params;
  params.bin = test_bin();
  params.spacing_mm = 0.2;
  params.outlier_probability = 0;
  s.cloud = render_top_view(s.truth, params);
  for (const auto& c : s.truth) s.detections.push_back({c, PelletClass::tilted, 0.01, 100, 1.0});
  s.plan.picks.resize(3);
  s.plan.picks[0].pickable = true;
  s.plan.picks[0].pick_point_mm = {470, -15, 116};
  s.plan.picks[1].pickable = false;
  s.plan.picks[1].reason = "covered";
  s.plan.picks[2].pickable = true;
  s.plan.picks[2].pick_point_mm = {530, -20, 115};
  s.plan.order = {0, 2, 1};
  s.plan.batch = {0};
  return s;
}

cv::Mat decode(const std::vector<std::uint8_t>& png) {
  return cv::imdecode(cv::Mat(1, static_cast<int>(png.size()), CV_8UC1, const_cast<std::uint8_t*>(png.data())),
                      cv::IMREAD_COLOR);
}

cv::Vec3b at(const cv::Mat& image, const ScanImageFrame& frame, double x, double y) {
  const Eigen::Vector2d p = frame.pixel(x, y);
  return image.at<cv::Vec3b>(static_cast<int>(p.y()), static_cast<int>(p.x()));
}

// Is there a pixel of exactly this colour within `radius` pixels of the base-frame point?
bool colour_near(const cv::Mat& image, const ScanImageFrame& frame, double x, double y,
                 const std::uint8_t (&bgr)[3], int radius = 2) {
  const Eigen::Vector2d p = frame.pixel(x, y);
  for (int dr = -radius; dr <= radius; ++dr) {
    for (int dc = -radius; dc <= radius; ++dc) {
      const int r = static_cast<int>(p.y()) + dr, c = static_cast<int>(p.x()) + dc;
      if (r < 0 || c < 0 || r >= image.rows || c >= image.cols) continue;
      const cv::Vec3b v = image.at<cv::Vec3b>(r, c);
      if (v[0] == bgr[0] && v[1] == bgr[1] && v[2] == bgr[2]) return true;
    }
  }
  return false;
}

bool grey(const cv::Vec3b& v) { return v[0] == v[1] && v[1] == v[2]; }

}  // namespace

TEST_CASE("scan image: size follows the bin and the scale") {
  const ScanImageFrame frame(test_bin(), 4.0, 6.0);
  CHECK(frame.width() == 4 * 132);
  CHECK(frame.map_height() == 4 * 92);
  const Scene s = three_pellets();
  const cv::Mat image = decode(render_scan_png({&s.cloud, &s.detections, &s.plan, "test"}, test_bin(), frame));
  REQUIRE_FALSE(image.empty());
  CHECK(image.cols == frame.width());
  CHECK(image.rows == frame.height());
  CHECK(image.channels() == 3);
}

TEST_CASE("scan image: outlines where the pellets are, coloured by their role") {
  const ScanImageFrame frame(test_bin());
  const Scene s = three_pellets();
  const cv::Mat image = decode(render_scan_png({&s.cloud, &s.detections, &s.plan, ""}, test_bin(), frame));
  REQUIRE_FALSE(image.empty());
  // Standing pellet: a circle of radius 6 around (470, -15), in the batch.
  for (const auto& [dx, dy] : {std::pair{6.0, 0.0}, {-6.0, 0.0}, {0.0, 6.0}, {0.0, -6.0}}) {
    CHECK(colour_near(image, frame, 470 + dx, -15 + dy, ScanImageColours::batch));
  }
  // Its inside is height map, not outline: brighter than the floor.
  const cv::Vec3b top = at(image, frame, 467, -12), floor = at(image, frame, 450, 30);
  CHECK(grey(top));
  CHECK(grey(floor));
  CHECK(int(top[0]) > int(floor[0]) + 30);
  CHECK_FALSE(colour_near(image, frame, 470, -25, ScanImageColours::batch));  // 4 mm outside
  // Lying pellet along x: 16 x 12 mm footprint around (520, 15), not pickable.
  CHECK(colour_near(image, frame, 528, 15, ScanImageColours::not_pickable));
  CHECK(colour_near(image, frame, 512, 15, ScanImageColours::not_pickable));
  CHECK(colour_near(image, frame, 520, 21, ScanImageColours::not_pickable));
  CHECK(colour_near(image, frame, 520, 15, ScanImageColours::not_pickable, 1));  // the cross
  CHECK_FALSE(colour_near(image, frame, 520, 15, ScanImageColours::batch, 20));
  // Tilted pellet: pickable after a rescan.
  CHECK(colour_near(image, frame, 530 + 6, -20, ScanImageColours::pickable));
}

TEST_CASE("scan image: a plan that does not match the detections is refused") {
  const ScanImageFrame frame(test_bin());
  Scene s = three_pellets();
  s.plan.picks.pop_back();
  CHECK_THROWS_AS(render_scan_png({&s.cloud, &s.detections, &s.plan, ""}, test_bin(), frame), Error);
  s = three_pellets();
  s.plan.batch = {5};
  CHECK_THROWS_AS(render_scan_png({&s.cloud, &s.detections, &s.plan, ""}, test_bin(), frame), Error);
}

TEST_CASE("scan files: PLY and PNG per scan, events appended a line each") {
  const auto dir = std::filesystem::temp_directory_path() / ("pelletcell_scan_files_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const Scene s = three_pellets();
  const ScanFiles files = write_scan_files(dir.string(), 7, s.cloud, s.detections, s.plan, test_bin());
  CHECK(files.ply_path == (dir / "scan_007.ply").string());
  CHECK(read_cloud(files.ply_path).size() == s.cloud.size());
  const cv::Mat png = cv::imread(files.png_path, cv::IMREAD_COLOR);
  CHECK(png.cols == ScanImageFrame(test_bin()).width());

  {
    EventLog log((dir / "events.jsonl").string());
    log.append(R"({"kind":"state","to":"scanning"})");
    log.append("{\"kind\":\"pick\",\n\"pellet\":3}");
  }
  std::ifstream in(dir / "events.jsonl");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  REQUIRE(lines.size() == 2);
  CHECK(lines[1] == "{\"kind\":\"pick\", \"pellet\":3}");
  CHECK_THROWS_AS(EventLog((dir / "missing" / "events.jsonl").string()), FileFormatError);
  std::filesystem::remove_all(dir);
}
