#pragma once
// What the camera readers (camera_io.cpp) and the scene reader (scene_io.cpp) share: the nesting
// bound, checked JSON fields (reader_fields.cpp) and the JSON camera object (files are read by
// sddt/input_file.hpp). Private to sddt::geometry. `name` is the file named in messages, `where`
// the field path ("camera.K").
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "sddt/camera.hpp"

namespace sddt::geometry_internal {

// Deepest nesting a camera or scene file may have. cv::FileStorage's YAML parser and Boost's
// XML parser (rapidxml) recurse once per level and overflow the stack on deeply nested input; no
// camera or scene file nests more than a few levels.
inline constexpr int kMaxNesting = 100;
enum class TextSyntax { kJson, kYaml, kXml };
// Throws sddt::InputError naming the file and the line where `text` nests deeper than
// kMaxNesting. A cheap over-estimate: flow brackets outside strings (JSON, YAML), block indentation
// levels and "- " / "? " indicators (YAML), open elements (XML).
void CheckNesting(const std::string& text, const std::string& name, TextSyntax syntax);

// Checks the nesting first.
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
