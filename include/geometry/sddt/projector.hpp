#pragma once
// Ray-plane projector: pixels of a sketch drawn on a camera image -> points on a physical surface
// -> sketch coordinates (a, b) in a surface frame S whose x,z-plane is the surface.
//
// Surface frame S (stored with the points as X_WS = T_world_surface):
//  - y_S is the plane normal pointing AWAY from the camera (the camera is on the -y side, it looks
//    along +y_S). With a right-handed frame and (a, b) = (x_S, z_S) this is the only choice for
//    which the sketch is not mirrored: plotted with a to the right and b up, it looks as it does
//    on the screen, and a loop drawn counter-clockwise on the screen has positive signed area.
//  - x_S is the camera's x axis (image right) projected into the plane, z_S = x_S x y_S (roughly
//    image up). When x_C is almost normal to the plane, z_S is -y_C (image up) projected into the
//    plane instead and x_S = y_S x z_S.
//  - the origin is the orthogonal projection onto the plane of the centroid of the 3D points,
//    so the sketch coordinates are centred (the frame depends on the pixels; X_WS says how).
//
// Depth modes:
//  - kPlane: intersect each pixel's ray with the scene's plane.
//  - kZ: p_C = z * (x_n, y_n, 1) with the per-pixel z-depth z (camera-frame z coordinate).
//  - kRange: p_C = r * d with d the unit ray (the paper's s = o + r(p) d).
//  For kZ and kRange the surface is the scene's plane when it has one, otherwise the least
//  squares plane of the 3D points; the sketch coordinates are the points' orthogonal projections
//  onto it and Projection::max_distance_to_plane says how far off the plane they were.
#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sddt/camera.hpp"

namespace sddt {

struct Plane {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // any length > 0, any sign
};

struct SurfaceFrame {
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  // Sketch coordinates (a, b) = (x_S, z_S) of world points (the y_S part is dropped).
  Eigen::Matrix2Xd ToSketch(const Eigen::Matrix3Xd& p_W) const;
  // World points of sketch coordinates (at y_S = 0).
  Eigen::Matrix3Xd ToWorld(const Eigen::Matrix2Xd& ab) const;
};

struct Scene {
  PinholeCamera camera;
  std::optional<Plane> plane;
  Eigen::Matrix2Xd pixels;                 // (u, v) per column
  std::optional<Eigen::VectorXd> depth_z;  // one per pixel
  std::optional<Eigen::VectorXd> range;    // one per pixel
};

enum class DepthMode { kPlane, kZ, kRange };
// "plane" | "z" | "range"; throws InputError otherwise.
DepthMode ParseDepthMode(const std::string& name);
const char* DepthModeName(DepthMode mode);

struct ProjectOptions {
  // A ray whose angle to the plane is below this (|cos(normal, ray)|, radians) is "parallel".
  double parallel_tolerance = 1e-6;
  bool IsValid(std::string* why) const;
};

struct Projection {
  Eigen::Matrix3Xd p_W;             // 3D points in the world
  Eigen::Matrix2Xd surface_points;  // sketch coordinates (a, b) = (x_S, z_S)
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  Plane plane;                       // the surface used, normal = y_S (unit)
  bool plane_was_fitted = false;     // kZ / kRange without a scene plane
  double max_distance_to_plane = 0;  // of p_W, in world units (0 up to round-off for kPlane)
};

// Throws InputError naming the pixel index for: a pixel outside the image or non-finite, a ray
// parallel to the plane, a plane behind the camera, a non-positive or non-finite depth; and for a
// missing depth array, a plane through the camera, or points on a line (no plane to fit).
Projection ProjectPixels(const Scene& scene, DepthMode mode, const ProjectOptions& options = {});

// The surface frame of `plane` seen by `camera`, with its origin at the projection of `origin`.
// Throws InputError when the plane passes through the camera centre.
SurfaceFrame MakeSurfaceFrame(const PinholeCamera& camera, const Plane& plane,
                              const Eigen::Vector3d& origin);

// Least squares plane through the points (centroid and smallest singular vector); throws
// InputError when there are fewer than 3 points or they are (numerically) collinear.
Plane FitPlane(const Eigen::Matrix3Xd& p_W);

// Scene JSON: {"camera": {"width", "height", "K", "dist", "T_world_camera"},
// "plane": {"point", "normal"}, "pixels": [[u, v], ...], "depth_z": [...], "range": [...]}.
// Instead of "camera", "camera_file": "PATH" (relative to the scene file; any format
// ReadCameraFile reads) with the pose in the scene's top-level "T_world_camera" (or in the camera
// file when it is JSON). `camera_override`, when given, replaces the intrinsics (sddt project
// --camera FILE); the pose then comes from the scene ("T_world_camera" or "camera.T_world_camera").
Scene ReadScene(const std::string& path, const std::optional<std::string>& camera_override = {});
// The same from text; `base_dir` resolves "camera_file" (without it, "camera_file" is an error,
// so this never touches the file system: the fuzz target relies on that).
Scene ReadSceneText(const std::string& text, const std::string& name,
                    const std::optional<std::string>& base_dir = {},
                    const std::optional<PinholeCamera>& camera_intrinsics = {});

// Output of `sddt project`: {"world_points", "surface_points", "points" (= surface_points, so the
// file is a sketch JSON), "T_world_surface" (4x4), "pixels", "depth", "plane",
// "max_distance_to_plane"}.
std::string ProjectionToJson(const Projection& projection, const Scene& scene, DepthMode mode);
// Sketch CSV: header "x,y" then the surface points, full precision.
std::string ProjectionToCsv(const Projection& projection);

}  // namespace sddt
