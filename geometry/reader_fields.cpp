// Checked reading of the camera and scene files' fields (see camera_io_internal.hpp): the whole
// file with a size limit, JSON with nlohmann's error prefix dropped, numbers, positive integers,
// matrices and poses. Every error names the file and the field.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <Eigen/SVD>

#include "camera_io_internal.hpp"
#include "sddt/error.hpp"

namespace sddt::geometry_internal {

using nlohmann::json;

constexpr std::uintmax_t kMaxFileBytes = 256u << 20;

std::string ReadWholeFile(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::exists(path, error)) throw InputError(path + ": no such file");
  if (!std::filesystem::is_regular_file(path, error))
    throw InputError(path + ": not a regular file");
  const std::uintmax_t size = std::filesystem::file_size(path, error);
  if (error || size > kMaxFileBytes)
    throw InputError(path + ": cannot read (too large or unreadable)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path + ": read error");
  return buffer.str();
}

json ParseJson(const std::string& text, const std::string& name) {
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    // parse_error (syntax, with line and column) or out_of_range (a number like 1e999).
    std::string message = e.what();
    // Drop nlohmann's "[json.exception.parse_error.101] " prefix.
    const auto bracket = message.find("] ");
    if (message.rfind("[json.exception", 0) == 0 && bracket != std::string::npos) {
      message = message.substr(bracket + 2);
    }
    throw InputError(name + ": invalid JSON: " + message);
  }
}

double Number(const json& j, const std::string& name, const std::string& where) {
  if (!j.is_number()) throw InputError(name + ": " + where + ": expected a number");
  const double value = j.get<double>();
  if (!std::isfinite(value)) throw InputError(name + ": " + where + ": expected a finite number");
  return value;
}

int PositiveInteger(const json& j, const std::string& name, const std::string& where) {
  if (!j.is_number()) throw InputError(name + ": " + where + ": expected a positive integer");
  const double value = j.get<double>();
  if (!(value >= 1 && value <= 1e9) || value != std::floor(value)) {
    throw InputError(name + ": " + where + ": expected a positive integer");
  }
  return static_cast<int>(value);
}

Eigen::MatrixXd NumberMatrix(const json& j, int rows, int cols, const std::string& name,
                             const std::string& where) {
  const std::string expected = name + ": " + where + ": expected a " + std::to_string(rows) + "x" +
                               std::to_string(cols) + " array of numbers";
  if (!j.is_array() || static_cast<int>(j.size()) != rows) throw InputError(expected);
  Eigen::MatrixXd m(rows, cols);
  for (int r = 0; r < rows; ++r) {
    const json& row = j[r];
    if (!row.is_array() || static_cast<int>(row.size()) != cols) throw InputError(expected);
    for (int c = 0; c < cols; ++c) {
      if (!row[c].is_number()) throw InputError(expected);
      m(r, c) =
          Number(row[c], name, where + "[" + std::to_string(r) + "][" + std::to_string(c) + "]");
    }
  }
  return m;
}

Eigen::VectorXd NumberVector(const json& j, const std::string& name, const std::string& where) {
  if (!j.is_array()) throw InputError(name + ": " + where + ": expected an array of numbers");
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) {
    v(static_cast<Eigen::Index>(i)) = Number(j[i], name, where + "[" + std::to_string(i) + "]");
  }
  return v;
}

Eigen::Vector3d Vector3(const json& j, const std::string& name, const std::string& where) {
  if (!j.is_array() || j.size() != 3) {
    throw InputError(name + ": " + where + ": expected an array of 3 numbers");
  }
  return NumberVector(j, name, where);
}

namespace {

Eigen::Isometry3d Pose(const Eigen::Matrix4d& T, const std::string& name,
                       const std::string& where) {
  const Eigen::RowVector4d last = T.row(3);
  if ((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    throw InputError(name + ": " + where + ": the last row must be [0, 0, 0, 1]");
  }
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double orthogonality = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (orthogonality > 1e-6) {
    std::ostringstream out;
    out << name << ": " << where
        << ": the rotation part is not orthonormal (|R^T R - I| = " << orthogonality << ")";
    throw InputError(out.str());
  }
  if (R.determinant() < 0) {
    throw InputError(name + ": " + where + ": the rotation part is a reflection (det < 0)");
  }
  // Snap to the nearest rotation so that rounding in the file does not leak into the maths.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = svd.matrixU() * svd.matrixV().transpose();
  X.translation() = T.topRightCorner<3, 1>();
  return X;
}

}  // namespace

Eigen::Isometry3d PoseFromJson(const json& j, const std::string& name, const std::string& where) {
  return Pose(NumberMatrix(j, 4, 4, name, where), name, where);
}

}  // namespace sddt::geometry_internal
