// Ray-plane projector: pixel -> undistorted ray -> 3D point (plane, z-depth or range) -> surface
// frame -> sketch coordinates. See include/sddt/projector.hpp for the frame conventions.
#include "sddt/projector.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>

#include <Eigen/SVD>
#include <nlohmann/json.hpp>

#include "sddt/error.hpp"
#include "sddt/sketch.hpp"

namespace sddt {
namespace {

std::string Str(double x) {
  std::ostringstream out;
  out.precision(6);
  out << x;
  return out.str();
}

std::string PixelText(const Eigen::Vector2d& p) {
  return "(" + Str(p.x()) + ", " + Str(p.y()) + ")";
}

nlohmann::json Columns(const Eigen::MatrixXd& m) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.cols(); ++i) {
    nlohmann::json column = nlohmann::json::array();
    for (Eigen::Index r = 0; r < m.rows(); ++r) column.push_back(m(r, i));
    out.push_back(std::move(column));
  }
  return out;
}

nlohmann::json Rows(const Eigen::MatrixXd& m) { return Columns(m.transpose()); }

}  // namespace

Eigen::Matrix2Xd SurfaceFrame::ToSketch(const Eigen::Matrix3Xd& p_W) const {
  const Eigen::Isometry3d X_SW = X_WS.inverse();
  Eigen::Matrix2Xd ab(2, p_W.cols());
  for (Eigen::Index i = 0; i < p_W.cols(); ++i) {
    const Eigen::Vector3d p_S = X_SW * p_W.col(i);
    ab.col(i) << p_S.x(), p_S.z();
  }
  return ab;
}

Eigen::Matrix3Xd SurfaceFrame::ToWorld(const Eigen::Matrix2Xd& ab) const {
  Eigen::Matrix3Xd p_W(3, ab.cols());
  for (Eigen::Index i = 0; i < ab.cols(); ++i) {
    p_W.col(i) = X_WS * Eigen::Vector3d(ab(0, i), 0.0, ab(1, i));
  }
  return p_W;
}

DepthMode ParseDepthMode(const std::string& name) {
  if (name == "plane") return DepthMode::kPlane;
  if (name == "z") return DepthMode::kZ;
  if (name == "range") return DepthMode::kRange;
  throw InputError("depth mode '" + name + "': expected plane, z or range");
}

const char* DepthModeName(DepthMode mode) {
  switch (mode) {
    case DepthMode::kPlane:
      return "plane";
    case DepthMode::kZ:
      return "z";
    case DepthMode::kRange:
      return "range";
  }
  return "?";
}

bool ProjectOptions::IsValid(std::string* why) const {
  if (!(parallel_tolerance >= 0 && parallel_tolerance < 1)) {
    if (why != nullptr) *why = "parallel_tolerance must be in [0, 1)";
    return false;
  }
  return true;
}

SurfaceFrame MakeSurfaceFrame(const PinholeCamera& camera, const Plane& plane,
                              const Eigen::Vector3d& origin) {
  const double length = plane.normal.norm();
  if (!(length > 0) || !std::isfinite(length))
    throw InputError("plane: the normal is zero or not finite");
  const Eigen::Vector3d n = plane.normal / length;
  const Eigen::Vector3d p_WO = camera.p_WO();
  const double signed_distance = n.dot(plane.point - p_WO);
  const double scale = 1.0 + (plane.point - p_WO).norm();
  if (!(std::abs(signed_distance) > 1e-12 * scale)) {
    throw InputError("plane: it passes through the camera centre (every ray is parallel to it)");
  }
  // y_S away from the camera: with (a, b) = (x_S, z_S) and x_S ~ image right this makes z_S ~
  // image up, so the sketch is not mirrored (see projector.hpp).
  const Eigen::Vector3d y = signed_distance > 0 ? n : Eigen::Vector3d(-n);
  const Eigen::Matrix3d R_WC = camera.X_WC.linear();
  Eigen::Vector3d x = R_WC.col(0) - R_WC.col(0).dot(y) * y;
  Eigen::Vector3d z;
  if (x.norm() > 1e-3) {
    x.normalize();
    z = x.cross(y);
  } else {
    // The image's x axis is (almost) along the normal: take image up instead.
    z = -R_WC.col(1) - (-R_WC.col(1)).dot(y) * y;
    z.normalize();
    x = y.cross(z);
  }
  SurfaceFrame frame;
  frame.X_WS.linear().col(0) = x;
  frame.X_WS.linear().col(1) = y;
  frame.X_WS.linear().col(2) = z;
  frame.X_WS.translation() = origin - y.dot(origin - plane.point) * y;
  return frame;
}

Plane FitPlane(const Eigen::Matrix3Xd& p_W) {
  if (p_W.cols() < 3) {
    throw InputError("cannot fit a plane to " + std::to_string(p_W.cols()) +
                     " points (need at least 3 that are not on a line)");
  }
  Plane plane;
  plane.point = p_W.rowwise().mean();
  const Eigen::Matrix3Xd centred = p_W.colwise() - plane.point;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeFullU);
  const Eigen::Vector3d s = svd.singularValues();
  if (!(s(1) > 1e-10 * s(0))) {
    throw InputError("cannot fit a plane: the points lie on a line (or coincide)");
  }
  plane.normal = svd.matrixU().col(2);
  return plane;
}

Projection ProjectPixels(const Scene& scene, DepthMode mode, const ProjectOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("project options: " + why);
  const PinholeCamera& camera = scene.camera;
  if (!camera.IsValid(&why)) throw InputError("camera: " + why);
  const Eigen::Index n = scene.pixels.cols();
  if (n == 0) throw InputError("pixels: empty");
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d pixel = scene.pixels.col(i);
    if (!pixel.allFinite())
      throw InputError("pixel " + std::to_string(i) + ": non-finite coordinates");
    if (!camera.Contains(pixel)) {
      throw InputError("pixel " + std::to_string(i) + ": " + PixelText(pixel) + " is outside the " +
                       std::to_string(camera.width) + "x" + std::to_string(camera.height) +
                       " image ([-0.5, width - 0.5] x [-0.5, height - 0.5])");
    }
  }
  const Eigen::VectorXd* depth = nullptr;
  if (mode == DepthMode::kZ || mode == DepthMode::kRange) {
    const auto& values = mode == DepthMode::kZ ? scene.depth_z : scene.range;
    const char* field = mode == DepthMode::kZ ? "depth_z" : "range";
    if (!values)
      throw InputError(std::string("depth mode '") + DepthModeName(mode) + "' needs \"" + field +
                       "\"");
    if (values->size() != n) {
      throw InputError(std::string(field) + ": expected one value per pixel (" + std::to_string(n) +
                       "), got " + std::to_string(values->size()));
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      const double value = (*values)(i);
      if (!std::isfinite(value) || !(value > 0)) {
        throw InputError("pixel " + std::to_string(i) + ": " + field + " = " + Str(value) +
                         " (expected a positive finite depth)");
      }
    }
    depth = &*values;
  }
  if (mode == DepthMode::kPlane && !scene.plane) {
    throw InputError(
        "depth mode 'plane' needs \"plane\": {\"point\": [x, y, z], \"normal\": [x, y, z]}");
  }

  const Eigen::Matrix2Xd normalised = UndistortPixels(camera, scene.pixels);
  const Eigen::Matrix3d R_WC = camera.X_WC.linear();
  const Eigen::Vector3d p_WO = camera.p_WO();
  Projection result;
  result.p_W.resize(3, n);

  std::optional<Eigen::Vector3d> unit_normal;
  if (scene.plane) {
    const double length = scene.plane->normal.norm();
    if (!(length > 0) || !std::isfinite(length))
      throw InputError("plane.normal: zero or not finite");
    unit_normal = scene.plane->normal / length;
  }
  if (mode == DepthMode::kPlane) {
    const Eigen::Vector3d& nrm = *unit_normal;
    const double numerator = nrm.dot(scene.plane->point - p_WO);
    if (!(std::abs(numerator) > 1e-12 * (1.0 + (scene.plane->point - p_WO).norm()))) {
      throw InputError("plane: it passes through the camera centre (every ray is parallel to it)");
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d d_W =
          (R_WC * Eigen::Vector3d(normalised(0, i), normalised(1, i), 1.0)).normalized();
      const double denominator = nrm.dot(d_W);
      if (!(std::abs(denominator) > options.parallel_tolerance)) {
        throw InputError("pixel " + std::to_string(i) + ": " + PixelText(scene.pixels.col(i)) +
                         ": its ray is parallel to the plane");
      }
      const double t = numerator / denominator;
      if (!(t > 0)) {
        throw InputError("pixel " + std::to_string(i) + ": " + PixelText(scene.pixels.col(i)) +
                         ": the plane is behind the camera along this pixel's ray");
      }
      result.p_W.col(i) = p_WO + t * d_W;
    }
  } else {
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d ray_C(normalised(0, i), normalised(1, i), 1.0);
      const Eigen::Vector3d p_C = mode == DepthMode::kZ
                                      ? Eigen::Vector3d((*depth)(i)*ray_C)
                                      : Eigen::Vector3d((*depth)(i)*ray_C.normalized());
      result.p_W.col(i) = camera.X_WC * p_C;
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!result.p_W.col(i).allFinite()) {
      throw InputError("pixel " + std::to_string(i) + ": the 3D point is not finite");
    }
    // The sketch range (sddt/sketch.hpp): a surface point, or the surface frame's origin (the
    // points' centroid), beyond it cannot be fitted; a ray almost parallel to the plane gets here.
    if (!(result.p_W.col(i).cwiseAbs().maxCoeff() <= kMaxSketchCoordinate)) {
      char text[160];
      std::snprintf(text, sizeof text,
                    ": the 3D point (%.6g, %.6g, %.6g) is outside the coordinate range |x|, |y|, "
                    "|z| <= %.0e",
                    result.p_W(0, i), result.p_W(1, i), result.p_W(2, i), kMaxSketchCoordinate);
      throw InputError("pixel " + std::to_string(i) + ": " + PixelText(scene.pixels.col(i)) + text);
    }
  }

  if (scene.plane) {
    result.plane = {scene.plane->point, *unit_normal};
  } else {
    result.plane = FitPlane(result.p_W);
    result.plane_was_fitted = true;
  }
  const Eigen::Vector3d centroid = result.p_W.rowwise().mean();
  const SurfaceFrame frame = MakeSurfaceFrame(camera, result.plane, centroid);
  result.X_WS = frame.X_WS;
  result.plane.normal = frame.X_WS.linear().col(1);
  result.surface_points = frame.ToSketch(result.p_W);
  const Eigen::Isometry3d X_SW = frame.X_WS.inverse();
  for (Eigen::Index i = 0; i < n; ++i) {
    result.max_distance_to_plane =
        std::max(result.max_distance_to_plane, std::abs((X_SW * result.p_W.col(i)).y()));
  }
  return result;
}

std::string ProjectionToJson(const Projection& projection, const Scene& scene, DepthMode mode) {
  nlohmann::json j;
  j["world_points"] = Columns(projection.p_W);
  j["surface_points"] = Columns(projection.surface_points);
  // The same points under the sketch reader's key, so the file is a sketch JSON as well.
  j["points"] = j["surface_points"];
  j["T_world_surface"] = Rows(projection.X_WS.matrix());
  j["pixels"] = Columns(scene.pixels);
  j["depth"] = DepthModeName(mode);
  j["plane"] = {
      {"point",
       {projection.plane.point.x(), projection.plane.point.y(), projection.plane.point.z()}},
      {"normal",
       {projection.plane.normal.x(), projection.plane.normal.y(), projection.plane.normal.z()}},
      {"fitted", projection.plane_was_fitted}};
  j["max_distance_to_plane"] = projection.max_distance_to_plane;
  return j.dump(1) + "\n";
}

std::string ProjectionToCsv(const Projection& projection) {
  std::string out = "x,y\n";
  char line[96];
  for (Eigen::Index i = 0; i < projection.surface_points.cols(); ++i) {
    std::snprintf(line, sizeof line, "%.17g,%.17g\n", projection.surface_points(0, i),
                  projection.surface_points(1, i));
    out += line;
  }
  return out;
}

}  // namespace sddt
