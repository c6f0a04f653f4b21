#pragma once
// Pinhole camera with OpenCV's distortion model, and the readers for the camera files that
// calibration tools write (scene JSON, ROS camera_info YAML, OpenCV calibration YAML/XML).
//
// Conventions: OpenCV camera axes (x right, y down, z forward); pixel (u, v) with u to the right,
// v down and the centre of the top-left pixel at (0, 0), so the image spans
// [-0.5, width - 0.5] x [-0.5, height - 0.5]. X_WC is the pose of the camera C in the world W
// (T_world_camera), i.e. p_W = X_WC * p_C.
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sddt {

struct PinholeCamera {
  int width = 0;   // pixels
  int height = 0;  // pixels
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  // OpenCV's [k1, k2, p1, p2, k3] ("plumb_bob" in ROS).
  Eigen::Matrix<double, 5, 1> dist = Eigen::Matrix<double, 5, 1>::Zero();
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();

  // Rejects non-positive sizes, a K that is not [[fx, s, cx], [0, fy, cy], [0, 0, 1]] with
  // fx, fy > 0, non-finite numbers and a pose whose rotation is not a rotation.
  bool IsValid(std::string* why) const;
  // Camera centre in the world.
  Eigen::Vector3d p_WO() const { return X_WC.translation(); }
  // True when (u, v) lies in [-0.5, width - 0.5] x [-0.5, height - 0.5].
  bool Contains(const Eigen::Vector2d& pixel) const;
};

// Undistorted normalised image coordinates (x/z, y/z in the camera frame) of each pixel:
// cv::undistortPoints followed by Newton steps on OpenCV's own projection (cv::projectPoints
// and its Jacobian), so the result reprojects onto the pixel to ~1e-12 px. Throws InputError
// naming the pixel index when a pixel is non-finite or the distortion cannot be inverted there.
Eigen::Matrix2Xd UndistortPixels(const PinholeCamera& camera, const Eigen::Matrix2Xd& pixels);

// Pixels of world points, distortion included (cv::projectPoints). Throws InputError naming the
// point index for a point that is not in front of the camera (z_C <= 0) or is non-finite.
Eigen::Matrix2Xd ProjectToImage(const PinholeCamera& camera, const Eigen::Matrix3Xd& p_W);

// Which format a camera file is in.
enum class CameraFileFormat {
  kAuto,        // from the extension and the contents
  kSceneJson,   // {"camera": {...}} or a bare {"width", "height", "K", "dist", ...} object
  kRosYaml,     // ROS camera_info YAML (camera_calibration_parsers)
  kOpenCvYaml,  // cv::FileStorage YAML (OpenCV's calibration sample, !!opencv-matrix nodes)
  kOpenCvXml,   // cv::FileStorage XML
};

// Reads the intrinsics (and, from a JSON file, optionally the pose) of a camera. A file without a
// pose gives X_WC = identity and *has_pose = false. Accepted field names:
//  - JSON: width, height, K (3x3), dist (4 or 5 numbers, optional: none means no distortion),
//    T_world_camera (4x4, optional here).
//  - ROS YAML: image_width, image_height, camera_matrix {rows: 3, cols: 3, data: [9]},
//    distortion_model (plumb_bob; absent means plumb_bob), distortion_coefficients {data: [5]}.
//  - OpenCV YAML/XML: image_width, image_height, camera_matrix, distortion_coefficients (also
//    the aliases cameraMatrix / K and dist_coeffs / distCoeffs / D, and cameraResolution [w, h]).
// More than 5 distortion coefficients are accepted only when the extra ones are zero. Errors
// name the file, the field and what was expected (and the line for YAML/XML syntax errors).
PinholeCamera ReadCameraFile(const std::string& path, bool* has_pose = nullptr,
                             CameraFileFormat format = CameraFileFormat::kAuto);
// The same from text already in memory; `name` is used in messages (and for kAuto, its
// extension). Never reads other files.
PinholeCamera ReadCameraText(const std::string& text, const std::string& name,
                             CameraFileFormat format = CameraFileFormat::kAuto,
                             bool* has_pose = nullptr);

// Writes the camera as scene-JSON camera object text (round-trips through ReadCameraText).
std::string CameraToJson(const PinholeCamera& camera);

}  // namespace sddt
