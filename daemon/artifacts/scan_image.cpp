#include "daemon/artifacts/scan_image.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/common/error.h"

namespace pelletcell::artifacts {
namespace {

constexpr int kCaptionHeightPx = 34;
constexpr std::uint8_t kNoDataGrey = 0;
constexpr int kFloorGrey = 50, kTopGrey = 235;

cv::Scalar colour(const std::uint8_t (&bgr)[3]) { return cv::Scalar(bgr[0], bgr[1], bgr[2]); }

cv::Point to_cv(const Eigen::Vector2d& p) {
  return cv::Point(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
}

// Highest point per pixel, mapped to grey between the floor and the top of the walls. Pixels
// between scan lines that got no point borrow their highest neighbour's value, so the sweep's
// line spacing does not show as stripes.
cv::Mat height_map(const PointCloud& cloud, const BinSpec& bin, const ScanImageFrame& frame) {
  cv::Mat top(frame.map_height(), frame.width(), CV_32F, cv::Scalar(-std::numeric_limits<float>::infinity()));
  for (const auto& p : cloud.points_base_mm) {
    if (!p.allFinite()) continue;
    const Eigen::Vector2d px = frame.pixel(p.x(), p.y());
    const int c = static_cast<int>(std::floor(px.x())), r = static_cast<int>(std::floor(px.y()));
    if (c < 0 || r < 0 || c >= top.cols || r >= top.rows) continue;
    float& cell = top.at<float>(r, c);
    cell = std::max(cell, p.z());
  }
  cv::Mat filled;
  cv::dilate(top, filled, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  const double z0 = bin.floor_z_mm, span = std::max(1.0, bin.wall_height_mm);
  cv::Mat grey(top.size(), CV_8UC1, cv::Scalar(kNoDataGrey));
  for (int r = 0; r < top.rows; ++r) {
    for (int c = 0; c < top.cols; ++c) {
      float z = top.at<float>(r, c);
      if (!std::isfinite(z)) z = filled.at<float>(r, c);
      if (!std::isfinite(z)) continue;
      const double t = std::clamp((z - z0) / span, 0.0, 1.0);
      grey.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(kFloorGrey + t * (kTopGrey - kFloorGrey));
    }
  }
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

// The pellet's outline seen from above: the convex hull of both end circles projected down.
std::vector<cv::Point> footprint(const Cylinder& pellet, const ScanImageFrame& frame) {
  const Eigen::Vector3d axis = pellet.axis.normalized();
  const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
  std::vector<cv::Point2f> projected;
  constexpr int kSamples = 48;
  for (const double end : {-0.5, 0.5}) {
    const Eigen::Vector3d cap = pellet.center_mm + end * pellet.length_mm * axis;
    for (int i = 0; i < kSamples; ++i) {
      const double a = 2.0 * M_PI * i / kSamples;
      const Eigen::Vector3d p = cap + pellet.radius_mm * (std::cos(a) * u + std::sin(a) * v);
      const Eigen::Vector2d px = frame.pixel(p.x(), p.y());
      projected.emplace_back(static_cast<float>(px.x()), static_cast<float>(px.y()));
    }
  }
  std::vector<cv::Point2f> hull;
  cv::convexHull(projected, hull);
  std::vector<cv::Point> outline;
  for (const auto& p : hull) outline.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
  return outline;
}

void draw_label(cv::Mat& image, const std::string& text, cv::Point at, const cv::Scalar& ink) {
  const double scale = 0.45;
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
  const cv::Point origin(at.x - size.width / 2, at.y + size.height / 2);
  cv::putText(image, text, origin, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3, cv::LINE_8);
  cv::putText(image, text, origin, cv::FONT_HERSHEY_SIMPLEX, scale, ink, 1, cv::LINE_8);
}

void check_plan(const ScanImageInput& input) {
  if (!input.cloud || !input.detections) throw Error("scan image: cloud and detections are required");
  if (!input.plan) return;
  const auto n = static_cast<int>(input.detections->size());
  if (static_cast<int>(input.plan->picks.size()) != n) {
    throw Error("scan image: the pick plan has " + std::to_string(input.plan->picks.size()) +
                " picks for " + std::to_string(n) + " detections");
  }
  for (const auto& list : {input.plan->order, input.plan->batch}) {
    for (const int i : list) {
      if (i < 0 || i >= n) throw Error("scan image: pick plan index " + std::to_string(i) + " out of range");
    }
  }
}

}  // namespace

ScanImageFrame::ScanImageFrame(const BinSpec& bin, double px_per_mm, double margin_mm)
    : x0_mm_(bin.x_min_mm - margin_mm), y1_mm_(bin.y_max_mm + margin_mm), px_per_mm_(px_per_mm) {
  if (!(px_per_mm > 0) || !(bin.x_max_mm > bin.x_min_mm) || !(bin.y_max_mm > bin.y_min_mm)) {
    throw ConfigError("scan image: the bin box and the scale must be positive");
  }
  width_ = static_cast<int>(std::ceil((bin.x_max_mm - bin.x_min_mm + 2 * margin_mm) * px_per_mm));
  map_height_ = static_cast<int>(std::ceil((bin.y_max_mm - bin.y_min_mm + 2 * margin_mm) * px_per_mm));
  caption_height_ = kCaptionHeightPx;
}

Eigen::Vector2d ScanImageFrame::pixel(double x_mm, double y_mm) const {
  return {(x_mm - x0_mm_) * px_per_mm_, (y1_mm_ - y_mm) * px_per_mm_};
}

std::vector<std::uint8_t> render_scan_png(const ScanImageInput& input, const BinSpec& bin,
                                          const ScanImageFrame& frame) {
  check_plan(input);
  cv::Mat image(frame.height(), frame.width(), CV_8UC3, cv::Scalar(30, 30, 30));
  height_map(*input.cloud, bin, frame).copyTo(image(cv::Rect(0, 0, frame.width(), frame.map_height())));
  cv::rectangle(image, to_cv(frame.pixel(bin.x_min_mm, bin.y_max_mm)),
                to_cv(frame.pixel(bin.x_max_mm, bin.y_min_mm)), cv::Scalar(128, 128, 128), 1, cv::LINE_8);

  const auto& detections = *input.detections;
  std::vector<int> order_number(detections.size(), 0);
  std::vector<bool> in_batch(detections.size(), false);
  if (input.plan) {
    for (std::size_t k = 0; k < input.plan->order.size(); ++k) order_number[input.plan->order[k]] = static_cast<int>(k) + 1;
    for (const int i : input.plan->batch) in_batch[i] = true;
  }
  for (std::size_t i = 0; i < detections.size(); ++i) {
    const bool pickable = !input.plan || input.plan->picks[i].pickable;
    const cv::Scalar ink = in_batch[i] ? colour(ScanImageColours::batch)
                           : pickable  ? colour(ScanImageColours::pickable)
                                       : colour(ScanImageColours::not_pickable);
    const auto outline = footprint(detections[i].pose, frame);
    cv::polylines(image, outline, true, ink, in_batch[i] ? 2 : 1, cv::LINE_8);
    const cv::Point centre = to_cv(frame.pixel(detections[i].pose.center_mm.x(), detections[i].pose.center_mm.y()));
    if (!pickable) {
      const int arm = static_cast<int>(std::lround(0.35 * detections[i].pose.radius_mm * frame.px_per_mm()));
      cv::line(image, centre + cv::Point(-arm, -arm), centre + cv::Point(arm, arm), ink, 1, cv::LINE_8);
      cv::line(image, centre + cv::Point(-arm, arm), centre + cv::Point(arm, -arm), ink, 1, cv::LINE_8);
    } else if (input.plan) {
      const Eigen::Vector3d& pick = input.plan->picks[i].pick_point_mm;
      cv::circle(image, to_cv(frame.pixel(pick.x(), pick.y())), 2, ink, cv::FILLED, cv::LINE_8);
    }
    if (order_number[i] > 0 && pickable) draw_label(image, std::to_string(order_number[i]), centre, ink);
  }
  const std::string caption = input.caption.empty() ? std::to_string(detections.size()) + " detections" : input.caption;
  const cv::Point line1(4, frame.map_height() + 14), line2(4, frame.map_height() + 29);
  cv::putText(image, caption, line1, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(230, 230, 230), 1, cv::LINE_8);
  int x = line2.x;
  for (const auto& [text, ink] : {std::pair{"batch (pick order)", colour(ScanImageColours::batch)},
                                  {"pickable after a rescan", colour(ScanImageColours::pickable)},
                                  {"not pickable", colour(ScanImageColours::not_pickable)}}) {
    cv::putText(image, text, cv::Point(x, line2.y), cv::FONT_HERSHEY_SIMPLEX, 0.35, ink, 1, cv::LINE_8);
    x += cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, 0.35, 1, nullptr).width + 14;
  }
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", image, png)) throw Error("scan image: PNG encoding failed");
  return png;
}

}  // namespace pelletcell::artifacts
