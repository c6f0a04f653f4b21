#pragma once
// What the camera readers (camera_io.cpp) and the scene reader (scene_io.cpp) share: reading a
// whole file, checked JSON fields (reader_fields.cpp) and the JSON camera object. Private to
// sddt::geometry. `name` is the file named in messages, `where` the field path ("camera.K").
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "sddt/camera.hpp"

namespace sddt::geometry_internal {

// The file's bytes; refuses missing, non-regular and over-large (256 MiB) files.
std::string ReadWholeFile(const std::string& path);

nlohmann::json ParseJson(const std::string& text, const std::string& name);
double Number(const nlohmann::json& j, const std::string& name, const std::string& where);
int PositiveInteger(const nlohmann::json& j, const std::string& name, const std::string& where);
Eigen::MatrixXd NumberMatrix(const nlohmann::json& j, int rows, int cols, const std::string& name,
                             const std::string& where);
Eigen::VectorXd NumberVector(const nlohmann::json& j, const std::string& name,
                             const std::string& where);
Eigen::Vector3d Vector3(const nlohmann::json& j, const std::string& name, const std::string& where);
// A 4x4 rigid transform, its rotation snapped to the nearest one.
Eigen::Isometry3d PoseFromJson(const nlohmann::json& j, const std::string& name,
                               const std::string& where);

// Throws naming the file and `prefix` when camera.IsValid fails.
void CheckCamera(const PinholeCamera& camera, const std::string& name, const std::string& prefix);
// A camera object {"width", "height", "K", "dist", "T_world_camera"}; `prefix` is "camera." or "".
PinholeCamera CameraFromJson(const nlohmann::json& j, const std::string& name,
                             const std::string& prefix, bool* has_pose);

}  // namespace sddt::geometry_internal
