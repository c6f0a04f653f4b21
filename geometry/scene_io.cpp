// The scene JSON of `sddt project`: a camera (inline, from a camera file or overridden), its
// pose, an optional plane and the sketched pixels with optional depths. See
// include/sddt/projector.hpp. Every error names the file and the field.
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "camera_io_internal.hpp"
#include "sddt/camera.hpp"
#include "sddt/error.hpp"
#include "sddt/input_file.hpp"
#include "sddt/projector.hpp"

namespace sddt {

using geometry_internal::CameraFromJson;
using geometry_internal::CheckCamera;
using geometry_internal::Number;
using geometry_internal::NumberVector;
using geometry_internal::ParseJson;
using geometry_internal::PoseFromJson;
using geometry_internal::Vector3;
using nlohmann::json;

Scene ReadSceneText(const std::string& text, const std::string& name,
                    const std::optional<std::string>& base_dir,
                    const std::optional<PinholeCamera>& camera_intrinsics) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw InputError(name + ": empty file");
  const json j = ParseJson(text, name);
  if (!j.is_object()) throw InputError(name + ": expected a JSON object at the top level");
  Scene scene;

  // Camera: intrinsics from the override, the inline "camera" or "camera_file"; pose from
  // "camera.T_world_camera", the top-level "T_world_camera" or a JSON camera file.
  std::optional<Eigen::Isometry3d> X_WC;
  std::string pose_field;
  bool have_intrinsics = false;
  if (j.contains("camera") && j.contains("camera_file") && !camera_intrinsics) {
    throw InputError(name + ": give either \"camera\" or \"camera_file\", not both");
  }
  if (camera_intrinsics) {
    scene.camera = *camera_intrinsics;
    have_intrinsics = true;
  }
  if (j.contains("camera")) {
    const json& c = j["camera"];
    if (!c.is_object()) throw InputError(name + ": camera: expected a JSON object");
    if (!have_intrinsics) {
      bool has_pose = false;
      scene.camera = CameraFromJson(c, name, "camera.", &has_pose);
      have_intrinsics = true;
      if (has_pose) X_WC = scene.camera.X_WC;
    } else if (c.contains("T_world_camera")) {
      X_WC = PoseFromJson(c["T_world_camera"], name, "camera.T_world_camera");
    }
    if (X_WC) pose_field = "camera.T_world_camera";
  }
  if (j.contains("camera_file") && !have_intrinsics) {
    if (!j["camera_file"].is_string()) throw InputError(name + ": camera_file: expected a string");
    if (!base_dir) {
      throw InputError(name + ": camera_file: not allowed here (no directory to resolve it in)");
    }
    std::filesystem::path file = j["camera_file"].get<std::string>();
    if (file.is_relative()) file = std::filesystem::path(*base_dir) / file;
    bool has_pose = false;
    scene.camera = ReadCameraFile(file.string(), &has_pose);
    have_intrinsics = true;
    if (has_pose) {
      X_WC = scene.camera.X_WC;
      pose_field = file.string() + ": T_world_camera";
    }
  }
  if (!have_intrinsics) {
    throw InputError(name + ": camera: missing (give \"camera\": {...} or \"camera_file\": PATH)");
  }
  if (j.contains("T_world_camera")) {
    if (!pose_field.empty() && pose_field == "camera.T_world_camera") {
      throw InputError(name +
                       ": T_world_camera: given twice (top level and camera.T_world_camera)");
    }
    X_WC = PoseFromJson(j["T_world_camera"], name, "T_world_camera");
  }
  if (!X_WC) {
    throw InputError(name + ": " +
                     (j.contains("camera") ? "camera.T_world_camera" : "T_world_camera") +
                     ": missing (the camera's pose, a 4x4 matrix)");
  }
  scene.camera.X_WC = *X_WC;
  CheckCamera(scene.camera, name, "camera: ");

  if (j.contains("plane") && !j["plane"].is_null()) {
    const json& p = j["plane"];
    if (!p.is_object())
      throw InputError(name + ": plane: expected {\"point\": [x, y, z], \"normal\": [x, y, z]}");
    for (const char* field : {"point", "normal"}) {
      if (!p.contains(field)) throw InputError(name + ": plane." + field + ": missing");
    }
    Plane plane;
    plane.point = Vector3(p["point"], name, "plane.point");
    plane.normal = Vector3(p["normal"], name, "plane.normal");
    if (!(plane.normal.norm() > 0) || !std::isfinite(plane.normal.norm())) {
      throw InputError(name + ": plane.normal: must be a non-zero finite vector");
    }
    scene.plane = plane;
  }

  if (!j.contains("pixels")) throw InputError(name + ": pixels: missing");
  const json& pixels = j["pixels"];
  if (!pixels.is_array()) throw InputError(name + ": pixels: expected an array of [u, v]");
  if (pixels.empty()) throw InputError(name + ": pixels: empty");
  scene.pixels.resize(2, static_cast<Eigen::Index>(pixels.size()));
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const std::string where = "pixels[" + std::to_string(i) + "]";
    const json& p = pixels[i];
    if (!p.is_array() || p.size() != 2) throw InputError(name + ": " + where + ": expected [u, v]");
    scene.pixels(0, static_cast<Eigen::Index>(i)) = Number(p[0], name, where + "[0]");
    scene.pixels(1, static_cast<Eigen::Index>(i)) = Number(p[1], name, where + "[1]");
  }
  for (const char* field : {"depth_z", "range"}) {
    if (!j.contains(field) || j[field].is_null()) continue;
    Eigen::VectorXd values = NumberVector(j[field], name, field);
    if (values.size() != scene.pixels.cols()) {
      throw InputError(name + ": " + field + ": expected one value per pixel (" +
                       std::to_string(scene.pixels.cols()) + "), got " +
                       std::to_string(values.size()));
    }
    (std::string(field) == "depth_z" ? scene.depth_z : scene.range) = std::move(values);
  }
  return scene;
}

Scene ReadScene(const std::string& path, const std::optional<std::string>& camera_override) {
  std::optional<PinholeCamera> intrinsics;
  if (camera_override) intrinsics = ReadCameraFile(*camera_override);
  const std::string base = std::filesystem::path(path).parent_path().string();
  return ReadSceneText(ReadInputFile(path, InputFileKind::kScene), path,
                       base.empty() ? std::string(".") : base, intrinsics);
}

}  // namespace sddt
