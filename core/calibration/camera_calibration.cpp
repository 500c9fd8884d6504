// The one translation unit of the calibration suite that sees OpenCV.
#include "core/calibration/camera_calibration.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/common/error.h"

namespace pelletcell {

namespace {

double sample(std::span<const std::uint8_t> grey, int width, int height, const Eigen::Vector2d& p) {
  const int u = std::clamp(static_cast<int>(std::lround(p.x())), 0, width - 1);
  const int v = std::clamp(static_cast<int>(std::lround(p.y())), 0, height - 1);
  return grey[static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u)];
}

// Mean grey of a few points around a square centre (robust to one pixel on an edge).
double square_grey(std::span<const std::uint8_t> grey, int width, int height,
                   const Eigen::Vector2d& c, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  double sum = 0;
  for (const double da : {-0.2, 0.0, 0.2})
    for (const double db : {-0.2, 0.0, 0.2}) sum += sample(grey, width, height, c + da * a + db * b);
  return sum / 9;
}

Eigen::Isometry3d from_rvec_tvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) T.linear()(i, j) = R.at<double>(i, j);
    T.translation()(i) = tvec.at<double>(i);
  }
  return T;
}

}  // namespace

std::optional<std::vector<Eigen::Vector2d>> find_checkerboard_corners(
    std::span<const std::uint8_t> grey, int width, int height, const CheckerboardGeometry& board) {
  if (width <= 0 || height <= 0 ||
      grey.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height))
    throw GeometryError("checkerboard: image of " + std::to_string(grey.size()) +
                        " bytes is not " + std::to_string(width) + " x " + std::to_string(height));
  if (board.inner_cols < 2 || board.inner_rows < 2)
    throw GeometryError("checkerboard: needs at least 2 x 2 inner corners");
  const cv::Mat image(height, width, CV_8UC1, const_cast<std::uint8_t*>(grey.data()));
  std::vector<cv::Point2f> found;
  const bool ok = cv::findChessboardCornersSB(
      image, cv::Size(board.inner_cols, board.inner_rows), found,
      cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_ACCURACY);
  const auto cols = static_cast<std::size_t>(board.inner_cols);
  if (!ok || found.size() != cols * static_cast<std::size_t>(board.inner_rows)) return std::nullopt;
  std::vector<Eigen::Vector2d> c;
  for (const auto& p : found) c.emplace_back(p.x, p.y);
  // OpenCV's order may be mirrored or turned by 180 deg against the board frame. Board +z faces the
  // camera, so board x cross board y must point away from the camera: negative in image (u, v).
  const Eigen::Vector2d a = c[1] - c[0], b = c[cols] - c[0];
  if (a.x() * b.y() - a.y() * b.x() > 0) {
    for (std::size_t r = 0; r < static_cast<std::size_t>(board.inner_rows); ++r)
      std::reverse(c.begin() + static_cast<std::ptrdiff_t>(r * cols),
                   c.begin() + static_cast<std::ptrdiff_t>((r + 1) * cols));
  }
  const Eigen::Vector2d a2 = c[1] - c[0], b2 = c[cols] - c[0];
  const double before = square_grey(grey, width, height, c[0] - 0.5 * a2 - 0.5 * b2, a2, b2);
  const double beside = square_grey(grey, width, height, c[0] + 0.5 * a2 - 0.5 * b2, a2, b2);
  if (before > beside) std::reverse(c.begin(), c.end());  // the dark square is at the far end
  return c;
}

CameraCalibrationResult calibrate_camera_checkerboard(const std::vector<CameraView>& views,
                                                      const CheckerboardGeometry& board, int width,
                                                      int height,
                                                      const CameraCalibrationOptions& options) {
  const auto n_corners = static_cast<std::size_t>(board.inner_cols * board.inner_rows);
  if (static_cast<int>(views.size()) < options.min_views)
    throw CalibrationRefused("camera calibration needs at least " + std::to_string(options.min_views) +
                             " checkerboard views, got " + std::to_string(views.size()));
  std::vector<std::vector<cv::Point3f>> object(views.size());
  std::vector<std::vector<cv::Point2f>> image(views.size());
  for (std::size_t v = 0; v < views.size(); ++v) {
    if (views[v].corners_px.size() != n_corners)
      throw GeometryError("camera calibration: view " + std::to_string(v) + " has " +
                          std::to_string(views[v].corners_px.size()) + " corners, the board " +
                          std::to_string(n_corners));
    for (int j = 0; j < board.inner_rows; ++j)
      for (int i = 0; i < board.inner_cols; ++i)
        object[v].emplace_back(static_cast<float>(i * board.square_mm),
                               static_cast<float>(j * board.square_mm), 0.f);
    for (const auto& p : views[v].corners_px)
      image[v].emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  cv::Mat K, dist, std_intr, std_extr, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  CameraCalibrationResult res;
  res.rms_px = cv::calibrateCamera(object, image, cv::Size(width, height), K, dist, rvecs, tvecs,
                                   std_intr, std_extr, per_view, cv::CALIB_FIX_K3);
  res.fx_px = K.at<double>(0, 0);
  res.fy_px = K.at<double>(1, 1);
  res.cx_px = K.at<double>(0, 2);
  res.cy_px = K.at<double>(1, 2);
  for (int i = 0; i < 5 && i < dist.cols * dist.rows; ++i)
    res.distortion[static_cast<std::size_t>(i)] = dist.at<double>(i);
  for (int i = 0; i < 4; ++i) res.sigma_px[static_cast<std::size_t>(i)] = std_intr.at<double>(i);
  for (int v = 0; v < per_view.rows; ++v) res.view_rms_px.push_back(per_view.at<double>(v));
  res.views = static_cast<int>(views.size());
  if (!(res.rms_px <= options.max_rms_px))
    throw CalibrationRefused("camera calibration: reprojection RMS " + std::to_string(res.rms_px) +
                             " px above " + std::to_string(options.max_rms_px) +
                             " px (wrong board size or corner order?)");

  // Each view gives T_base_camera = T_base_board * T_camera_board^-1; average them.
  std::vector<Eigen::Isometry3d> poses;
  Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
  Eigen::Vector4d q_sum = Eigen::Vector4d::Zero();
  for (std::size_t v = 0; v < views.size(); ++v) {
    const Eigen::Isometry3d T_camera_board = from_rvec_tvec(rvecs[v], tvecs[v]);
    res.view_T_camera_board.push_back(T_camera_board);
    const Eigen::Isometry3d T = views[v].T_base_board * T_camera_board.inverse();
    poses.push_back(T);
    t_sum += T.translation();
    Eigen::Quaterniond q(T.linear());
    if (!poses.empty() && q.coeffs().dot(Eigen::Quaterniond(poses[0].linear()).coeffs()) < 0)
      q.coeffs() = -q.coeffs();
    q_sum += q.coeffs();
  }
  Eigen::Quaterniond q_mean;
  q_mean.coeffs() = q_sum.normalized();
  res.T_base_camera.linear() = q_mean.toRotationMatrix();
  res.T_base_camera.translation() = t_sum / static_cast<double>(poses.size());
  res.view_T_base_camera = poses;
  for (const auto& T : poses) {
    res.pose_spread_mm = std::max(res.pose_spread_mm, translation_distance_mm(T, res.T_base_camera));
    res.pose_spread_deg = std::max(res.pose_spread_deg, rotation_distance_deg(T, res.T_base_camera));
  }
  res.camera_pose = to_kuka(res.T_base_camera);
  return res;
}

}  // namespace pelletcell
