// Readers for camera files (the camera object of a scene JSON, ROS camera_info YAML, OpenCV
// calibration YAML/XML). YAML goes through cv::FileStorage (a ROS file is YAML without OpenCV's
// "%YAML:1.0" header, which is prepended in memory), OpenCV's XML layout through
// Boost.PropertyTree (cv::FileStorage's XML parser crashes on some malformed files) and JSON
// through nlohmann-json. The scene JSON reader (scene_io.cpp) shares the JSON camera object and
// the field helpers (reader_fields.cpp) through camera_io_internal.hpp.
// Every error names the file and the field (or the line of a syntax error).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <sstream>
#include <vector>

#include <boost/property_tree/ptree.hpp>
#include <boost/property_tree/xml_parser.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "camera_io_internal.hpp"
#include "sddt/camera.hpp"
#include "sddt/error.hpp"
#include "sddt/input_file.hpp"

namespace sddt {
namespace {

using nlohmann::json;

// OpenCV calibration files may give the image size as cameraResolution: [width, height].
void SetSizeFromResolution(const std::vector<double>& wh, const std::string& name,
                           PinholeCamera* camera) {
  if (wh.size() != 2) throw InputError(name + ": cameraResolution: expected [width, height]");
  for (int i = 0; i < 2; ++i) {
    if (!(wh[i] >= 1 && wh[i] <= 1e9) || wh[i] != std::floor(wh[i])) {
      throw InputError(name + ": cameraResolution: expected two positive integers");
    }
  }
  camera->width = static_cast<int>(wh[0]);
  camera->height = static_cast<int>(wh[1]);
}

// A matrix node's rows and cols (-1: not given) must agree with the number of its data values.
void CheckMatrixCount(int rows, int cols, std::size_t count, const std::string& name,
                      const std::string& data_where) {
  if (rows > 0 && cols > 0 && static_cast<double>(rows) * cols != static_cast<double>(count)) {
    throw InputError(name + ": " + data_where + ": expected rows x cols = " + std::to_string(rows) +
                     "x" + std::to_string(cols) + " numbers, got " + std::to_string(count));
  }
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string Extension(const std::string& name) {
  return Lower(std::filesystem::path(name).extension().string());
}

// Distortion [k1, k2, p1, p2(, k3, ...)]: 4 or 5 numbers, more only when the extra ones are 0.
Eigen::Matrix<double, 5, 1> Distortion(const Eigen::VectorXd& d, const std::string& name,
                                       const std::string& where) {
  Eigen::Matrix<double, 5, 1> out = Eigen::Matrix<double, 5, 1>::Zero();
  if (d.size() == 0) return out;  // no distortion
  if (d.size() < 4) {
    throw InputError(name + ": " + where +
                     ": expected [k1, k2, p1, p2, k3] (4 or 5 numbers), got " +
                     std::to_string(d.size()));
  }
  for (Eigen::Index i = 5; i < d.size(); ++i) {
    if (d(i) != 0) {
      throw InputError(name + ": " + where + "[" + std::to_string(i) +
                       "]: only OpenCV's 5-coefficient model [k1, k2, p1, p2, k3] is supported; "
                       "the higher-order coefficients must be 0");
    }
  }
  out.head(std::min<Eigen::Index>(5, d.size())) = d.head(std::min<Eigen::Index>(5, d.size()));
  return out;
}

}  // namespace

namespace geometry_internal {

void CheckCamera(const PinholeCamera& camera, const std::string& name, const std::string& prefix) {
  std::string why;
  if (!camera.IsValid(&why)) throw InputError(name + ": " + prefix + why);
}

// A camera object {"width", "height", "K", "dist", "T_world_camera"}; `prefix` is "camera." or "".
PinholeCamera CameraFromJson(const json& j, const std::string& name, const std::string& prefix,
                             bool* has_pose) {
  if (!j.is_object()) {
    throw InputError(name + ": " +
                     (prefix.empty() ? "top level" : prefix.substr(0, prefix.size() - 1)) +
                     ": expected a JSON object");
  }
  PinholeCamera camera;
  for (const char* field : {"width", "height", "K"}) {
    if (!j.contains(field)) throw InputError(name + ": " + prefix + field + ": missing");
  }
  camera.width = PositiveInteger(j["width"], name, prefix + "width");
  camera.height = PositiveInteger(j["height"], name, prefix + "height");
  camera.K = NumberMatrix(j["K"], 3, 3, name, prefix + "K");
  if (j.contains("dist")) {
    camera.dist = Distortion(NumberVector(j["dist"], name, prefix + "dist"), name, prefix + "dist");
  }
  const bool pose = j.contains("T_world_camera");
  if (pose) camera.X_WC = PoseFromJson(j["T_world_camera"], name, prefix + "T_world_camera");
  if (has_pose != nullptr) *has_pose = pose;
  CheckCamera(camera, name, prefix);
  return camera;
}

}  // namespace geometry_internal

namespace {

using geometry_internal::CameraFromJson;
using geometry_internal::CheckCamera;
using geometry_internal::ParseJson;

PinholeCamera ReadCameraJson(const std::string& text, const std::string& name, bool* has_pose) {
  const json j = ParseJson(text, name);
  if (!j.is_object()) throw InputError(name + ": expected a JSON object at the top level");
  if (j.contains("camera")) return CameraFromJson(j["camera"], name, "camera.", has_pose);
  return CameraFromJson(j, name, "", has_pose);
}

// ---------------------------------------------------------------------------------------------
// cv::FileStorage YAML (ROS camera_info and OpenCV calibration files).

// OpenCV 4.6 puts the "(line): message" text of a parse error into cv::Exception::func and the
// function name into ::err; take whichever holds the line. `line_offset` undoes a prepended header.
std::string FileStorageMessage(const cv::Exception& e, int line_offset) {
  static const std::regex kLine(R"(^\s*\((\d+)\):\s*(.*)$)");
  for (const std::string& text : {e.func, e.err, e.msg}) {
    std::smatch match;
    if (std::regex_match(text, match, kLine)) {
      const int line = std::max(1, std::stoi(match[1].str()) - line_offset);
      return "line " + std::to_string(line) + ": " + match[2].str();
    }
  }
  return e.err.empty() ? std::string("cannot parse") : e.err;
}

bool IsNumber(const cv::FileNode& n) { return n.isInt() || n.isReal(); }

double FsNumber(const cv::FileNode& n, const std::string& name, const std::string& where) {
  if (!IsNumber(n)) throw InputError(name + ": " + where + ": expected a number");
  const double value = n.real();
  if (!std::isfinite(value)) throw InputError(name + ": " + where + ": expected a finite number");
  return value;
}

int FsPositiveInteger(const cv::FileNode& n, const std::string& name, const std::string& where) {
  if (n.empty() || n.isNone()) throw InputError(name + ": " + where + ": missing");
  if (!IsNumber(n)) throw InputError(name + ": " + where + ": expected a positive integer");
  const double value = n.real();
  if (!(value >= 1 && value <= 1e9) || value != std::floor(value)) {
    throw InputError(name + ": " + where + ": expected a positive integer");
  }
  return static_cast<int>(value);
}

// A matrix node: {rows, cols, [dt,] data: [...]} (ROS and OpenCV) or a plain sequence. Returns the
// numbers in row-major order.
std::vector<double> FsMatrixData(const cv::FileNode& n, const std::string& name,
                                 const std::string& where, int* rows, int* cols) {
  cv::FileNode data = n;
  *rows = -1;
  *cols = -1;
  if (n.isMap()) {
    const cv::FileNode r = n["rows"], c = n["cols"];
    if (!r.empty() && !r.isNone()) *rows = FsPositiveInteger(r, name, where + ".rows");
    if (!c.empty() && !c.isNone()) *cols = FsPositiveInteger(c, name, where + ".cols");
    data = n["data"];
    if (data.empty() || data.isNone()) throw InputError(name + ": " + where + ".data: missing");
  }
  std::vector<double> values;
  const std::string data_where = n.isMap() ? where + ".data" : where;
  if (data.isSeq()) {
    values.reserve(data.size());
    int index = 0;
    for (auto it = data.begin(); it != data.end(); ++it, ++index) {
      values.push_back(FsNumber(*it, name, data_where + "[" + std::to_string(index) + "]"));
    }
  } else if (IsNumber(data)) {
    values.push_back(FsNumber(data, name, data_where));
  } else {
    throw InputError(name + ": " + data_where + ": expected a sequence of numbers");
  }
  CheckMatrixCount(*rows, *cols, values.size(), name, data_where);
  return values;
}

cv::FileNode FirstOf(const cv::FileNode& root, std::initializer_list<const char*> keys,
                     std::string* found) {
  for (const char* key : keys) {
    cv::FileNode n = root[key];
    if (!n.empty() && !n.isNone()) {
      *found = key;
      return n;
    }
  }
  *found = *keys.begin();
  return cv::FileNode();
}

// OpenCV's YAML/XML parsers read the buffer as a C string and crash on some embedded control
// bytes (found by fuzzing); no calibration file contains them, so refuse them up front.
void RejectControlBytes(const std::string& text, const std::string& name) {
  int line = 1;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte == '\n') ++line;
    if ((byte < 0x20 && byte != '\n' && byte != '\r' && byte != '\t') || byte == 0x7f) {
      char code[8];
      std::snprintf(code, sizeof code, "0x%02x", byte);
      throw InputError(name + ": line " + std::to_string(line) + ": unexpected control byte " +
                       code);
    }
  }
}

PinholeCamera ReadCameraYaml(const std::string& text, const std::string& name) {
  RejectControlBytes(text, name);
  geometry_internal::CheckNesting(text, name, geometry_internal::TextSyntax::kYaml);
  std::string contents = text;
  int line_offset = 0;
  // cv::FileStorage insists on OpenCV's header; a ROS camera_info file has none.
  const std::size_t start = contents.find_first_not_of(" \t\r\n");
  if (start == std::string::npos || contents.compare(start, 5, "%YAML") != 0) {
    contents = "%YAML:1.0\n" + contents;
    line_offset = 1;
  }
  PinholeCamera camera;
  try {
    const int flags =
        cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML;
    cv::FileStorage fs(contents, flags);
    if (!fs.isOpened()) throw InputError(name + ": cannot parse as YAML");
    const cv::FileNode root = fs.root();
    if (!root.isMap()) throw InputError(name + ": expected a mapping at the top level");

    std::string key;
    const cv::FileNode width = FirstOf(root, {"image_width", "width"}, &key);
    if (!width.empty()) {
      camera.width = FsPositiveInteger(width, name, key);
      const cv::FileNode height = FirstOf(root, {"image_height", "height"}, &key);
      camera.height = FsPositiveInteger(height, name, key);
    } else {
      const cv::FileNode resolution = FirstOf(root, {"cameraResolution"}, &key);
      if (resolution.empty()) throw InputError(name + ": image_width: missing");
      int rows, cols;
      const std::vector<double> wh = FsMatrixData(resolution, name, key, &rows, &cols);
      SetSizeFromResolution(wh, name, &camera);
    }

    const cv::FileNode k_node = FirstOf(root, {"camera_matrix", "cameraMatrix", "K"}, &key);
    if (k_node.empty()) throw InputError(name + ": camera_matrix: missing");
    int rows, cols;
    const std::vector<double> k = FsMatrixData(k_node, name, key, &rows, &cols);
    if (k.size() != 9 || (rows > 0 && rows != 3) || (cols > 0 && cols != 3)) {
      throw InputError(name + ": " + key + ": expected a 3x3 matrix (rows: 3, cols: 3, 9 numbers)");
    }
    for (int i = 0; i < 9; ++i) camera.K(i / 3, i % 3) = k[i];

    const cv::FileNode model = root["distortion_model"];
    if (!model.empty() && !model.isNone()) {
      if (!model.isString()) throw InputError(name + ": distortion_model: expected a string");
      const std::string m = model.string();
      if (m != "plumb_bob" && m != "rational_polynomial") {
        throw InputError(name + ": distortion_model: '" + m +
                         "' is not supported (expected plumb_bob: OpenCV's [k1, k2, p1, p2, k3])");
      }
    }
    const cv::FileNode d_node =
        FirstOf(root, {"distortion_coefficients", "dist_coeffs", "distCoeffs", "D"}, &key);
    if (!d_node.empty()) {
      const std::vector<double> d = FsMatrixData(d_node, name, key, &rows, &cols);
      if (rows > 1 && cols > 1) throw InputError(name + ": " + key + ": expected a vector");
      camera.dist = Distortion(Eigen::Map<const Eigen::VectorXd>(d.data(), d.size()), name, key);
    }
  } catch (const Error&) {
    throw;
  } catch (const cv::Exception& e) {
    throw InputError(name + ": " + FileStorageMessage(e, line_offset));
  } catch (const std::exception& e) {
    // OpenCV's parser lets a few std exceptions through on malformed input (found by fuzzing,
    // e.g. std::length_error on a stray byte after "rows:").
    throw InputError(name + ": cannot parse as YAML (" + std::string(e.what()) + ")");
  }
  CheckCamera(camera, name, "");
  return camera;
}

// ---------------------------------------------------------------------------------------------
// OpenCV XML through Boost.PropertyTree: cv::FileStorage's XML parser dereferences a null pointer
// on some malformed files (found by fuzzing: `<?xml vn= ` then the end of the file), and a reader
// of user files must not crash. The layout is cv::FileStorage's: <opencv_storage> holding one
// element per field, matrices as <rows>, <cols>, <dt>, <data> with whitespace-separated numbers.

std::vector<double> XmlNumbers(const boost::property_tree::ptree& node, const std::string& name,
                               const std::string& where) {
  std::istringstream in(node.get_value<std::string>());
  std::vector<double> values;
  std::string token;
  while (in >> token) {
    char* end = nullptr;
    const double value = std::strtod(token.c_str(), &end);
    if (end != token.c_str() + token.size() || !std::isfinite(value)) {
      throw InputError(name + ": " + where + "[" + std::to_string(values.size()) +
                       "]: expected a finite number, got '" + token.substr(0, 40) + "'");
    }
    values.push_back(value);
  }
  return values;
}

int XmlPositiveInteger(const boost::property_tree::ptree& node, const std::string& name,
                       const std::string& where) {
  const std::vector<double> v = XmlNumbers(node, name, where);
  if (v.size() != 1 || !(v[0] >= 1 && v[0] <= 1e9) || v[0] != std::floor(v[0])) {
    throw InputError(name + ": " + where + ": expected a positive integer");
  }
  return static_cast<int>(v[0]);
}

const boost::property_tree::ptree* XmlFirstOf(const boost::property_tree::ptree& root,
                                              std::initializer_list<const char*> keys,
                                              std::string* found) {
  for (const char* key : keys) {
    if (const auto child = root.get_child_optional(key)) {
      *found = key;
      return &*child;
    }
  }
  *found = *keys.begin();
  return nullptr;
}

std::vector<double> XmlMatrixData(const boost::property_tree::ptree& node, const std::string& name,
                                  const std::string& where, int* rows, int* cols) {
  *rows = -1;
  *cols = -1;
  if (!node.get_child_optional("data")) return XmlNumbers(node, name, where);
  if (const auto r = node.get_child_optional("rows"))
    *rows = XmlPositiveInteger(*r, name, where + ".rows");
  if (const auto c = node.get_child_optional("cols"))
    *cols = XmlPositiveInteger(*c, name, where + ".cols");
  const std::vector<double> values = XmlNumbers(node.get_child("data"), name, where + ".data");
  CheckMatrixCount(*rows, *cols, values.size(), name, where + ".data");
  return values;
}

PinholeCamera ReadCameraXml(const std::string& text, const std::string& name) {
  namespace pt = boost::property_tree;
  geometry_internal::CheckNesting(text, name, geometry_internal::TextSyntax::kXml);
  pt::ptree tree;
  try {
    std::istringstream in(text);
    pt::read_xml(in, tree);
  } catch (const pt::xml_parser_error& e) {
    throw InputError(name + ": line " + std::to_string(std::max<unsigned long>(1, e.line())) +
                     ": " + e.message());
  } catch (const pt::ptree_error& e) {
    throw InputError(name + ": cannot parse as XML (" + std::string(e.what()) + ")");
  }
  const auto storage = tree.get_child_optional("opencv_storage");
  if (!storage)
    throw InputError(name + ": expected an <opencv_storage> root element (cv::FileStorage XML)");
  const pt::ptree& root = *storage;
  PinholeCamera camera;
  std::string key;
  if (const pt::ptree* width = XmlFirstOf(root, {"image_width", "width"}, &key)) {
    camera.width = XmlPositiveInteger(*width, name, key);
    const pt::ptree* height = XmlFirstOf(root, {"image_height", "height"}, &key);
    if (height == nullptr) throw InputError(name + ": image_height: missing");
    camera.height = XmlPositiveInteger(*height, name, key);
  } else if (const pt::ptree* resolution = XmlFirstOf(root, {"cameraResolution"}, &key)) {
    int rows, cols;
    const std::vector<double> wh = XmlMatrixData(*resolution, name, key, &rows, &cols);
    SetSizeFromResolution(wh, name, &camera);
  } else {
    throw InputError(name + ": image_width: missing");
  }
  const pt::ptree* k_node = XmlFirstOf(root, {"camera_matrix", "cameraMatrix", "K"}, &key);
  if (k_node == nullptr) throw InputError(name + ": camera_matrix: missing");
  int rows, cols;
  const std::vector<double> k = XmlMatrixData(*k_node, name, key, &rows, &cols);
  if (k.size() != 9 || (rows > 0 && rows != 3) || (cols > 0 && cols != 3)) {
    throw InputError(name + ": " + key + ": expected a 3x3 matrix (rows: 3, cols: 3, 9 numbers)");
  }
  for (int i = 0; i < 9; ++i) camera.K(i / 3, i % 3) = k[i];
  if (const pt::ptree* d_node =
          XmlFirstOf(root, {"distortion_coefficients", "dist_coeffs", "distCoeffs", "D"}, &key)) {
    const std::vector<double> d = XmlMatrixData(*d_node, name, key, &rows, &cols);
    if (rows > 1 && cols > 1) throw InputError(name + ": " + key + ": expected a vector");
    camera.dist = Distortion(Eigen::Map<const Eigen::VectorXd>(d.data(), d.size()), name, key);
  }
  CheckCamera(camera, name, "");
  return camera;
}

CameraFileFormat DetectFormat(const std::string& text, const std::string& name) {
  const std::string ext = Extension(name);
  if (ext == ".json") return CameraFileFormat::kSceneJson;
  if (ext == ".xml") return CameraFileFormat::kOpenCvXml;
  const std::size_t start = text.find_first_not_of(" \t\r\n");
  const bool has_header = start != std::string::npos && text.compare(start, 5, "%YAML") == 0;
  if (ext == ".yaml" || ext == ".yml") {
    return has_header ? CameraFileFormat::kOpenCvYaml : CameraFileFormat::kRosYaml;
  }
  if (start == std::string::npos) return CameraFileFormat::kRosYaml;  // empty: YAML reports it
  if (text[start] == '{') return CameraFileFormat::kSceneJson;
  if (text[start] == '<') return CameraFileFormat::kOpenCvXml;
  return has_header ? CameraFileFormat::kOpenCvYaml : CameraFileFormat::kRosYaml;
}

}  // namespace

PinholeCamera ReadCameraText(const std::string& text, const std::string& name,
                             CameraFileFormat format, bool* has_pose) {
  if (has_pose != nullptr) *has_pose = false;
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw InputError(name + ": empty file");
  if (format == CameraFileFormat::kAuto) format = DetectFormat(text, name);
  switch (format) {
    case CameraFileFormat::kSceneJson:
      return ReadCameraJson(text, name, has_pose);
    case CameraFileFormat::kRosYaml:
    case CameraFileFormat::kOpenCvYaml:
      return ReadCameraYaml(text, name);
    case CameraFileFormat::kOpenCvXml:
      return ReadCameraXml(text, name);
    case CameraFileFormat::kAuto:
      break;
  }
  throw InputError(name + ": unknown camera file format");
}

PinholeCamera ReadCameraFile(const std::string& path, bool* has_pose, CameraFileFormat format) {
  return ReadCameraText(ReadInputFile(path, InputFileKind::kCamera), path, format, has_pose);
}

std::string CameraToJson(const PinholeCamera& camera) {
  json j;
  j["width"] = camera.width;
  j["height"] = camera.height;
  json K = json::array();
  for (int r = 0; r < 3; ++r) K.push_back({camera.K(r, 0), camera.K(r, 1), camera.K(r, 2)});
  j["K"] = K;
  j["dist"] = json::array();
  for (int i = 0; i < 5; ++i) j["dist"].push_back(camera.dist(i));
  json T = json::array();
  const Eigen::Matrix4d M = camera.X_WC.matrix();
  for (int r = 0; r < 4; ++r) T.push_back({M(r, 0), M(r, 1), M(r, 2), M(r, 3)});
  j["T_world_camera"] = T;
  return j.dump(2);
}

}  // namespace sddt
