// Model construction, validation and the versioned JSON model file (nlohmann-json). Every field
// is checked on load and a bad one is reported as "<file>: field 'base.mu': expected ...".
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>

#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include "sddt/atomic_file.hpp"
#include "sddt/error.hpp"
#include "sddt/model.hpp"
#include "sddt/policy.hpp"

namespace sddt {
namespace {

// Ordered, so provenance keeps the key order it was written with.
using Json = nlohmann::ordered_json;
using OrderedJson = nlohmann::ordered_json;

constexpr const char* kFormatName = "sddt-model";
constexpr double kRigidTolerance = 1e-9;

bool IsRigid(const Eigen::Matrix4d& T, std::string* why) {
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  std::string reason;
  if (!T.allFinite()) {
    reason = "has non-finite entries";
  } else if ((T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > kRigidTolerance) {
    reason = "last row is not 0 0 0 1";
  } else if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() >
             kRigidTolerance) {
    reason = "rotation block is not orthonormal (to 1e-9)";
  } else if (R.determinant() < 0.0) {
    reason = "rotation block is a reflection (determinant -1)";
  }
  if (why != nullptr) *why = reason;
  return reason.empty();
}

// Reads fields with the dotted path of each one, so every error names the offending field.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& message) const {
    throw InputError(source_ + ": field '" + field + "': " + message);
  }

  static std::string Join(const std::string& prefix, const std::string& key) {
    return prefix.empty() ? key : prefix + "." + key;
  }

  const Json& Get(const Json& object, const std::string& prefix, const std::string& key,
                  const std::string& expected) const {
    const auto it = object.find(key);
    if (it == object.end()) Fail(Join(prefix, key), "missing; expected " + expected);
    return *it;
  }

  const Json& Object(const Json& object, const std::string& prefix, const std::string& key) const {
    const Json& value = Get(object, prefix, key, "an object");
    if (!value.is_object()) Fail(Join(prefix, key), "expected an object, found " + TypeOf(value));
    return value;
  }

  // A finite number in [lo, hi] (in (lo, hi] when lo_open).
  double Number(const Json& value, const std::string& field, double lo, double hi,
                bool lo_open = false) const {
    const std::string expected = "expected a number in " + std::string(lo_open ? "(" : "[") +
                                 ShortestNumber(lo) + ", " + ShortestNumber(hi) + "]";
    if (!value.is_number()) Fail(field, expected + ", found " + TypeOf(value));
    const double v = value.get<double>();
    if (!std::isfinite(v) || v < lo || v > hi || (lo_open && v == lo)) {
      Fail(field, expected + ", found " + value.dump());
    }
    return v;
  }
  double Number(const Json& object, const std::string& prefix, const std::string& key, double lo,
                double hi, bool lo_open = false) const {
    return Number(Get(object, prefix, key, "a number"), Join(prefix, key), lo, hi, lo_open);
  }
  double Finite(const Json& value, const std::string& field) const {
    const double max = std::numeric_limits<double>::max();
    return Number(value, field, -max, max);
  }

  // An integer in [lo, hi]. nlohmann keeps a non-negative integer as unsigned (so 2^64 - 1 is not
  // -1): it is compared as unsigned before any conversion.
  long long Integer(const Json& value, const std::string& field, long long lo,
                    long long hi) const {
    const std::string expected =
        "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    if (!value.is_number_integer()) Fail(field, expected + ", found " + Describe(value));
    if (value.is_number_unsigned()) {
      const std::uint64_t u = value.get<std::uint64_t>();
      if (hi < 0 || u > static_cast<std::uint64_t>(hi) ||
          (lo > 0 && u < static_cast<std::uint64_t>(lo))) {
        Fail(field, expected + ", found " + value.dump());
      }
      return static_cast<long long>(u);
    }
    const std::int64_t v = value.get<std::int64_t>();
    if (v < lo || v > hi) Fail(field, expected + ", found " + value.dump());
    return v;
  }
  long long Integer(const Json& object, const std::string& prefix, const std::string& key,
                    long long lo, long long hi) const {
    return Integer(Get(object, prefix, key, "an integer"), Join(prefix, key), lo, hi);
  }

  // Two numbers, each in [-max_abs, max_abs].
  Eigen::Vector2d Vector2(const Json& object, const std::string& prefix, const std::string& key,
                          double max_abs) const {
    const Json& value = Get(object, prefix, key, "an array of 2 numbers");
    const std::string field = Join(prefix, key);
    if (!value.is_array() || value.size() != 2) {
      Fail(field, "expected an array of 2 numbers, found " + Describe(value));
    }
    return Eigen::Vector2d(Number(value[0], field + "[0]", -max_abs, max_abs),
                           Number(value[1], field + "[1]", -max_abs, max_abs));
  }

  static std::string TypeOf(const Json& value) {
    if (value.is_number()) return "a number";
    return std::string("a ") + value.type_name();
  }
  static std::string Describe(const Json& value) {
    if (value.is_array()) return "an array of " + std::to_string(value.size());
    if (value.is_number() || value.is_boolean() || value.is_null()) return value.dump();
    return TypeOf(value);
  }

 private:
  std::string source_;
};

InnArchitecture ReadArchitecture(const Reader& reader, const Json& root) {
  const std::string p = "architecture";
  const Json& a = reader.Object(root, "", p);
  InnArchitecture arch;
  // Each in the range InnArchitecture::IsValid accepts, so the casts to int are exact.
  arch.blocks = static_cast<int>(reader.Integer(a, p, "blocks", 1, InnArchitecture::kMaxBlocks));
  arch.width = static_cast<int>(reader.Integer(a, p, "width", 1, InnArchitecture::kMaxWidth));
  arch.depth = static_cast<int>(reader.Integer(a, p, "depth", 1, InnArchitecture::kMaxDepth));
  arch.fourier_frequencies = static_cast<int>(reader.Integer(
      a, p, "fourier_frequencies", 0, InnArchitecture::kMaxFourierFrequencies));
  arch.clamp = reader.Number(a, p, "clamp", 0.0, InnArchitecture::kMaxClamp, /*lo_open=*/true);
  const Json& activation = reader.Get(a, p, "activation", "\"tanh\" or \"silu\"");
  if (!activation.is_string()) {
    reader.Fail("architecture.activation",
                "expected \"tanh\" or \"silu\", found " + Reader::Describe(activation));
  }
  try {
    arch.activation = ActivationFromString(activation.get<std::string>());
  } catch (const InputError&) {
    reader.Fail("architecture.activation",
                "expected \"tanh\" or \"silu\", found " + activation.dump());
  }
  // What is left: the parameter count (64-bit, bounded by InnArchitecture::kMaxParameters).
  std::string why;
  if (!arch.IsValid(&why)) reader.Fail(p, why);
  return arch;
}

Eigen::VectorXd ReadParameters(const Reader& reader, const Json& root,
                               const InnArchitecture& arch) {
  const Json& value = reader.Get(root, "", "parameters", "an array of numbers");
  if (!value.is_array()) {
    reader.Fail("parameters", "expected an array of numbers, found " + Reader::TypeOf(value));
  }
  const auto expected = static_cast<std::size_t>(arch.NumParameters());  // <= kMaxParameters
  if (value.size() != expected) {
    reader.Fail("parameters", "expected " + std::to_string(expected) +
                                  " numbers for the architecture (" + arch.Describe() +
                                  "), found " + std::to_string(value.size()));
  }
  Eigen::VectorXd parameters(static_cast<Eigen::Index>(expected));
  for (std::size_t i = 0; i < expected; ++i) {
    parameters[static_cast<Eigen::Index>(i)] =
        reader.Finite(value[i], "parameters[" + std::to_string(i) + "]");
  }
  return parameters;
}

BaseSystemParams ReadBase(const Reader& reader, const Json& root) {
  using Limits = BaseSystemParams;
  const std::string p = "base";
  const Json& b = reader.Object(root, "", p);
  BaseSystemParams base;
  base.mu = reader.Number(b, p, "mu", Limits::kMinRate, Limits::kMaxRate);
  base.alpha = reader.Number(b, p, "alpha", Limits::kMinRate, Limits::kMaxRate);
  base.radius = reader.Number(b, p, "radius", Limits::kMinRadius, Limits::kMaxRadius);
  base.centre = reader.Vector2(b, p, "centre", Limits::kMaxCentre);
  base.angular_speed =
      reader.Number(b, p, "angular_speed", Limits::kMinRate, Limits::kMaxRate);
  // Compared without a conversion: 2^64 - 1 read as a signed number would be -1.
  const Json& direction = reader.Get(b, p, "direction", "+1 or -1");
  const bool plus = direction.is_number_unsigned() ? direction.get<std::uint64_t>() == 1
                    : direction.is_number_integer() && direction.get<std::int64_t>() == 1;
  const bool minus = direction.is_number_integer() && !direction.is_number_unsigned() &&
                     direction.get<std::int64_t>() == -1;
  if (!plus && !minus) {
    reader.Fail("base.direction", "expected +1 or -1, found " + Reader::Describe(direction));
  }
  base.direction = plus ? 1 : -1;
  return base;
}

Normalisation ReadNormalisation(const Reader& reader, const Json& root) {
  const std::string p = "normalisation";
  const Json& n = reader.Object(root, "", p);
  Normalisation normalisation;
  normalisation.centre = reader.Vector2(n, p, "centre", Model::kMaxCoordinate);
  normalisation.scale = reader.Number(n, p, "scale", Model::kMinScale, Model::kMaxScale);
  return normalisation;
}

Eigen::Isometry3d ReadTransform(const Reader& reader, const Json& root) {
  const std::string field = "T_world_surface";
  const Json& value = reader.Get(root, "", field, "a 4x4 array of arrays (row-major)");
  if (!value.is_array() || value.size() != 4) {
    reader.Fail(field,
                "expected a 4x4 array of arrays (row-major), found " + Reader::Describe(value));
  }
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r) {
    const Json& row = value[static_cast<std::size_t>(r)];
    const std::string row_field = field + "[" + std::to_string(r) + "]";
    if (!row.is_array() || row.size() != 4) {
      reader.Fail(row_field, "expected an array of 4 numbers, found " + Reader::Describe(row));
    }
    for (int c = 0; c < 4; ++c) {
      const Json& entry = row[static_cast<std::size_t>(c)];
      const std::string entry_field = row_field + "[" + std::to_string(c) + "]";
      // The translation (column 3 of rows 0-2) is a position in sketch units; the rest is checked
      // as a rotation below.
      T(r, c) = c == 3 && r < 3
                    ? reader.Number(entry, entry_field, -Model::kMaxCoordinate, Model::kMaxCoordinate)
                    : reader.Finite(entry, entry_field);
    }
  }
  std::string why;
  if (!IsRigid(T, &why)) reader.Fail(field, "expected a rigid transform, but its " + why);
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  X_WS.matrix() = T;
  return X_WS;
}

}  // namespace

Model Model::Identity(double radius, const Eigen::Vector2d& centre,
                      const InnArchitecture& architecture) {
  // The radius becomes the normalisation's scale and the centre its centre.
  if (!(radius >= kMinScale && radius <= kMaxScale)) {
    throw InputError("Model::Identity: radius must be a number in [" + ShortestNumber(kMinScale) +
                     ", " + ShortestNumber(kMaxScale) + "], got " + ShortestNumber(radius));
  }
  if (!(centre.array().abs() <= kMaxCoordinate).all()) {
    throw InputError("Model::Identity: each coordinate of the centre must be a number in [-" +
                     ShortestNumber(kMaxCoordinate) + ", " + ShortestNumber(kMaxCoordinate) +
                     "]");
  }
  std::string why;
  if (!architecture.IsValid(&why)) throw InputError("Model::Identity: architecture: " + why);
  Model model;
  model.architecture = architecture;
  model.parameters = CouplingInn(architecture).parameters();
  model.base = BaseSystemParams();  // unit circle about 0 in normalised coordinates
  model.normalisation.centre = centre;
  model.normalisation.scale = radius;
  return model;
}

bool Model::IsValid(std::string* why) const {
  std::string reason;
  std::string sub;
  if (!architecture.IsValid(&sub)) {
    reason = "architecture: " + sub;
  } else if (parameters.size() != architecture.NumParameters()) {
    reason = "parameters: expected " + std::to_string(architecture.NumParameters()) +
             " for the architecture, found " + std::to_string(parameters.size());
  } else if (!parameters.allFinite()) {
    reason = "parameters: not all finite";
  } else if (!base.IsValid(&sub)) {
    reason = "base: " + sub;
  } else if (!(normalisation.centre.array().abs() <= kMaxCoordinate).all()) {
    reason = "normalisation.centre: each coordinate must be a number in [-" +
             ShortestNumber(kMaxCoordinate) + ", " + ShortestNumber(kMaxCoordinate) + "]";
  } else if (!(normalisation.scale >= kMinScale && normalisation.scale <= kMaxScale)) {
    reason = "normalisation.scale: must be a number in [" + ShortestNumber(kMinScale) + ", " +
             ShortestNumber(kMaxScale) + "], found " + ShortestNumber(normalisation.scale);
  } else if (!IsRigid(X_WS.matrix(), &sub)) {
    reason = "T_world_surface: not a rigid transform: its " + sub;
  } else if (!(X_WS.translation().array().abs() <= kMaxCoordinate).all()) {
    reason = "T_world_surface: each translation entry must be a number in [-" +
             ShortestNumber(kMaxCoordinate) + ", " + ShortestNumber(kMaxCoordinate) + "]";
  } else if (!provenance_json.empty()) {
    const Json provenance = Json::parse(provenance_json, nullptr, /*allow_exceptions=*/false);
    if (!provenance.is_object()) reason = "provenance: not the text of a JSON object";
  }
  if (why != nullptr) *why = reason;
  return reason.empty();
}

std::string ModelToJsonString(const Model& model) {
  std::string why;
  if (!model.IsValid(&why)) throw InputError("cannot write an invalid model: " + why);
  OrderedJson root;
  root["format"] = kFormatName;
  root["version"] = Model::kFormatVersion;
  const InnArchitecture& a = model.architecture;
  root["architecture"] = {{"blocks", a.blocks}, {"width", a.width},
                          {"depth", a.depth},   {"fourier_frequencies", a.fourier_frequencies},
                          {"clamp", a.clamp},   {"activation", ToString(a.activation)}};
  // Placeholder, replaced by the compact array below (one number per line would make files of
  // tens of thousands of lines).
  constexpr const char* kPlaceholder = "\"@parameters@\"";
  root["parameters"] = "@parameters@";
  const BaseSystemParams& b = model.base;
  root["base"] = {{"mu", b.mu},
                  {"alpha", b.alpha},
                  {"radius", b.radius},
                  {"centre", {b.centre.x(), b.centre.y()}},
                  {"angular_speed", b.angular_speed},
                  {"direction", b.direction}};
  root["normalisation"] = {
      {"centre", {model.normalisation.centre.x(), model.normalisation.centre.y()}},
      {"scale", model.normalisation.scale}};
  OrderedJson T = OrderedJson::array();
  const Eigen::Matrix4d& M = model.X_WS.matrix();
  for (int r = 0; r < 4; ++r) T.push_back({M(r, 0), M(r, 1), M(r, 2), M(r, 3)});
  root["T_world_surface"] = T;
  if (!model.provenance_json.empty()) {
    root["provenance"] = OrderedJson::parse(model.provenance_json);
  }
  // nlohmann prints the shortest decimal that parses back to the same double: bit-identical.
  const std::string parameters =
      OrderedJson(std::vector<double>(model.parameters.data(),
                                      model.parameters.data() + model.parameters.size()))
          .dump();
  std::string text = root.dump(2);
  text.replace(text.find(kPlaceholder), std::char_traits<char>::length(kPlaceholder), parameters);
  return text + "\n";
}

Model ModelFromJsonString(const std::string& text, const std::string& source_name) {
  const Reader reader(source_name);
  Json root;
  try {
    root = Json::parse(text);
  } catch (const Json::parse_error& e) {
    throw InputError(source_name + ": not valid JSON: " + e.what());
  } catch (const Json::exception& e) {
    // The parser also throws out_of_range, e.g. for a number beyond the range of a double.
    throw InputError(source_name + ": not valid JSON: " + e.what());
  }
  if (!root.is_object()) {
    throw InputError(source_name + ": expected a JSON object at the top level, found " +
                     Reader::TypeOf(root));
  }
  const Json& format = reader.Get(root, "", "format", "\"sddt-model\"");
  if (!format.is_string() || format.get<std::string>() != kFormatName) {
    reader.Fail("format", "expected \"sddt-model\", found " + format.dump());
  }
  const Json& version = reader.Get(root, "", "version", "the integer 1");
  if (!version.is_number_integer()) {
    reader.Fail("version", "expected the integer " + std::to_string(Model::kFormatVersion) +
                               ", found " + Reader::Describe(version));
  }
  // Unsigned first: a huge unsigned version must not wrap onto a known one.
  if (!version.is_number_unsigned() ||
      version.get<std::uint64_t>() != static_cast<std::uint64_t>(Model::kFormatVersion)) {
    reader.Fail("version", "this file has format version " + version.dump() +
                               "; this sddt reads version " +
                               std::to_string(Model::kFormatVersion));
  }
  Model model;
  model.architecture = ReadArchitecture(reader, root);
  model.parameters = ReadParameters(reader, root, model.architecture);
  model.base = ReadBase(reader, root);
  model.normalisation = ReadNormalisation(reader, root);
  model.X_WS = ReadTransform(reader, root);
  if (const auto it = root.find("provenance"); it != root.end()) {
    if (!it->is_object()) {
      reader.Fail("provenance", "expected an object, found " + Reader::TypeOf(*it));
    }
    model.provenance_json = it->dump();
  }
  std::string why;
  if (!model.IsValid(&why)) throw InputError(source_name + ": " + why);
  // A well-formed file can still hold a network that overflows (finite but huge weights, or
  // scales that underflow): refused here, naming the file, instead of by every command later.
  try {
    const Policy policy(model);
  } catch (const Error& e) {
    reader.Fail("parameters", e.what());
  }
  return model;
}

void SaveModel(const Model& model, const std::string& path) {
  WriteFileAtomically(path, ModelToJsonString(model));
}

Model LoadModel(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (fs::is_directory(status)) throw InputError(path + ": is a directory, not a model file");
  const std::string limit = std::to_string(Model::kMaxFileBytes >> 20) + " MiB";
  if (fs::is_regular_file(status)) {
    const std::uintmax_t size = fs::file_size(path, error);
    if (!error && size > Model::kMaxFileBytes) {
      throw InputError(path + ": the model file has " + std::to_string(size) +
                       " bytes; at most " + limit + " are read");
    }
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the model file");
  // Bounded also for what has no size (a FIFO, a character device): one byte past the limit is
  // enough to refuse.
  std::string text;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > Model::kMaxFileBytes) {
      throw InputError(path + ": the model file is larger than " + limit + "; it is not read");
    }
  }
  if (in.bad()) throw InputError(path + ": read failed");
  return ModelFromJsonString(text, path);
}

}  // namespace sddt
