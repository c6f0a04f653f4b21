// Pinhole camera maths on top of OpenCV's calib3d (projectPoints / undistortPoints), so that our
// distortion model is exactly OpenCV's.
#include "sddt/camera.hpp"

#include <cmath>
#include <sstream>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "sddt/error.hpp"

namespace sddt {
namespace {

cv::Mat CameraMatrix(const PinholeCamera& camera) {
  cv::Mat K(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) K.at<double>(r, c) = camera.K(r, c);
  return K;
}

cv::Mat DistortionVector(const PinholeCamera& camera) {
  cv::Mat d(5, 1, CV_64F);
  for (int i = 0; i < 5; ++i) d.at<double>(i) = camera.dist(i);
  return d;
}

bool AllFinite(const Eigen::Ref<const Eigen::MatrixXd>& m) { return m.allFinite(); }

std::string Str(double x) {
  std::ostringstream out;
  out.precision(6);
  out << x;
  return out.str();
}

void ThrowIfInvalid(const PinholeCamera& camera) {
  std::string why;
  if (!camera.IsValid(&why)) throw InputError("camera: " + why);
}

}  // namespace

bool PinholeCamera::IsValid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  if (width <= 0 || height <= 0) {
    return fail("width and height must be positive (got " + std::to_string(width) + "x" +
                std::to_string(height) + ")");
  }
  if (!AllFinite(K)) return fail("K has a non-finite entry");
  if (!(K(0, 0) > 0) || !(K(1, 1) > 0)) return fail("K: fx and fy must be positive");
  // OpenCV's projection ignores skew and assumes the last row is [0, 0, 1]: refuse anything else
  // rather than silently use a different camera.
  if (K(0, 1) != 0) return fail("K[0][1]: skew must be 0 (OpenCV's pinhole model has none)");
  if (K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1) {
    return fail("K: expected [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]");
  }
  if (!AllFinite(dist)) return fail("dist has a non-finite entry");
  if (!AllFinite(X_WC.matrix())) return fail("T_world_camera has a non-finite entry");
  const Eigen::Matrix3d R = X_WC.linear();
  const double orthogonality = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (orthogonality > 1e-6) {
    return fail("T_world_camera: the rotation part is not orthonormal (|R^T R - I| = " +
                Str(orthogonality) + ")");
  }
  if (R.determinant() < 0) return fail("T_world_camera: the rotation part is a reflection");
  return true;
}

bool PinholeCamera::Contains(const Eigen::Vector2d& pixel) const {
  return pixel.allFinite() && pixel.x() >= -0.5 && pixel.x() <= width - 0.5 && pixel.y() >= -0.5 &&
         pixel.y() <= height - 0.5;
}

Eigen::Matrix2Xd UndistortPixels(const PinholeCamera& camera, const Eigen::Matrix2Xd& pixels) {
  ThrowIfInvalid(camera);
  const int n = static_cast<int>(pixels.cols());
  Eigen::Matrix2Xd normalised(2, n);
  if (n == 0) return normalised;
  for (int i = 0; i < n; ++i) {
    if (!pixels.col(i).allFinite()) {
      throw InputError("pixel " + std::to_string(i) + ": non-finite coordinates");
    }
  }
  const cv::Mat K = CameraMatrix(camera);
  const cv::Mat dist = DistortionVector(camera);
  std::vector<cv::Point2d> source(n), initial;
  for (int i = 0; i < n; ++i) source[i] = {pixels(0, i), pixels(1, i)};
  if (camera.dist.isZero()) {
    // No distortion: the inverse is exact.
    for (int i = 0; i < n; ++i) {
      normalised(0, i) = (pixels(0, i) - camera.K(0, 2)) / camera.K(0, 0);
      normalised(1, i) = (pixels(1, i) - camera.K(1, 2)) / camera.K(1, 1);
    }
    return normalised;
  }
  // OpenCV's fixed-point iteration is a good start but stops at ~1e-6; Newton steps on
  // cv::projectPoints (whose Jacobian w.r.t. the translation equals the one w.r.t. the normalised
  // point for points at z = 1 and a zero pose) polish it to round-off.
  cv::undistortPoints(
      source, initial, K, dist, cv::noArray(), cv::noArray(),
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  std::vector<cv::Point3d> points(n);
  for (int i = 0; i < n; ++i) points[i] = {initial[i].x, initial[i].y, 1.0};
  const cv::Mat zero = cv::Mat::zeros(3, 1, CV_64F);
  std::vector<cv::Point2d> projected;
  cv::Mat jacobian;
  std::vector<double> residual(n, 0.0);
  for (int iteration = 0; iteration < 8; ++iteration) {
    cv::projectPoints(points, zero, zero, K, dist, projected, jacobian);
    bool converged = true;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d r(projected[i].x - source[i].x, projected[i].y - source[i].y);
      residual[i] = r.norm();
      Eigen::Matrix2d J;
      // Columns 3..5 of the Jacobian are d(pixel)/d(tvec).
      J << jacobian.at<double>(2 * i, 3), jacobian.at<double>(2 * i, 4),
          jacobian.at<double>(2 * i + 1, 3), jacobian.at<double>(2 * i + 1, 4);
      const double det = J.determinant();
      if (!std::isfinite(det) || std::abs(det) < 1e-300) continue;
      const Eigen::Vector2d step = J.inverse() * r;
      if (!step.allFinite()) continue;
      points[i].x -= step.x();
      points[i].y -= step.y();
      if (step.norm() > 1e-15 * (1.0 + std::hypot(points[i].x, points[i].y))) converged = false;
    }
    if (converged) break;
  }
  cv::projectPoints(points, zero, zero, K, dist, projected, jacobian);
  for (int i = 0; i < n; ++i) {
    const double error = std::hypot(projected[i].x - source[i].x, projected[i].y - source[i].y);
    const double scale = 1.0 + std::hypot(source[i].x, source[i].y);
    if (!(error <= 1e-9 * scale) || !std::isfinite(points[i].x) || !std::isfinite(points[i].y)) {
      throw InputError("pixel " + std::to_string(i) +
                       ": the distortion model cannot be inverted there (reprojection error " +
                       Str(error) + " px)");
    }
    // Beyond the fold of a strong radial distortion the model maps a second, unphysical ray onto
    // the same pixel; there the map reverses orientation.
    const double det = jacobian.at<double>(2 * i, 3) * jacobian.at<double>(2 * i + 1, 4) -
                       jacobian.at<double>(2 * i, 4) * jacobian.at<double>(2 * i + 1, 3);
    if (!(det > 0)) {
      throw InputError("pixel " + std::to_string(i) +
                       ": beyond the fold of the distortion model (no physical ray)");
    }
    normalised(0, i) = points[i].x;
    normalised(1, i) = points[i].y;
  }
  return normalised;
}

Eigen::Matrix2Xd ProjectToImage(const PinholeCamera& camera, const Eigen::Matrix3Xd& p_W) {
  ThrowIfInvalid(camera);
  const int n = static_cast<int>(p_W.cols());
  Eigen::Matrix2Xd pixels(2, n);
  if (n == 0) return pixels;
  const Eigen::Isometry3d X_CW = camera.X_WC.inverse();
  std::vector<cv::Point3d> p_C(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p = X_CW * p_W.col(i);
    if (!p.allFinite()) throw InputError("point " + std::to_string(i) + ": non-finite");
    if (!(p.z() > 0)) {
      throw InputError("point " + std::to_string(i) +
                       ": not in front of the camera (z_C = " + Str(p.z()) + ")");
    }
    p_C[i] = {p.x(), p.y(), p.z()};
  }
  // The points are already in the camera frame: a zero pose avoids a Rodrigues round trip.
  const cv::Mat zero = cv::Mat::zeros(3, 1, CV_64F);
  std::vector<cv::Point2d> projected;
  cv::projectPoints(p_C, zero, zero, CameraMatrix(camera), DistortionVector(camera), projected);
  for (int i = 0; i < n; ++i) pixels.col(i) << projected[i].x, projected[i].y;
  return pixels;
}

}  // namespace sddt
