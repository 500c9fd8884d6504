#pragma once
// The picture of one scan, seen from above: a grey height map of the cloud over the bin (dark =
// floor, bright = high), each detection's footprint outline, its pick-order number, the batch
// highlighted and the pellets that cannot be picked crossed out. PNG bytes; OpenCV stays inside
// scan_image.cpp.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/cloud/point_cloud.h"
#include "core/config/cell_config.h"
#include "core/detection/detector.h"
#include "core/picking/pick_planner.h"

namespace pelletcell::artifacts {

// Where a base-frame point lands in the picture: x to the right, y up, the bin's inner box plus a
// margin, then a caption strip below.
class ScanImageFrame {
 public:
  ScanImageFrame(const BinSpec& bin, double px_per_mm = 4.0, double margin_mm = 6.0);
  int width() const { return width_; }
  int height() const { return map_height_ + caption_height_; }
  int map_height() const { return map_height_; }
  Eigen::Vector2d pixel(double x_mm, double y_mm) const;  // column, row (sub-pixel)
  double px_per_mm() const { return px_per_mm_; }

 private:
  double x0_mm_, y1_mm_, px_per_mm_;
  int width_, map_height_, caption_height_;
};

// Outline colours (B, G, R), so tests and readers agree on what a colour means.
struct ScanImageColours {
  static constexpr std::uint8_t batch[3] = {0, 255, 0};          // picked from this scan
  static constexpr std::uint8_t pickable[3] = {255, 160, 0};     // pickable, after a rescan
  static constexpr std::uint8_t not_pickable[3] = {0, 0, 255};   // crossed out
};

struct ScanImageInput {
  const PointCloud* cloud = nullptr;
  const std::vector<Detection>* detections = nullptr;
  const PickPlan* plan = nullptr;  // may be null: outlines only, no order or batch
  std::string caption;             // e.g. "scan 3: 12 detections, 9 in the batch"
};

// Throws Error when the plan does not match the detections or PNG encoding fails.
std::vector<std::uint8_t> render_scan_png(const ScanImageInput& input, const BinSpec& bin,
                                          const ScanImageFrame& frame);

}  // namespace pelletcell::artifacts
