#include "convert.hpp"

#include <cstring>
#include <set>

#include <nlohmann/json.hpp>

#include "sddt/error.hpp"

namespace sddt::python {
namespace {

ErrorTypes& MutableErrors() {
  static ErrorTypes* types = new ErrorTypes();  // lives as long as the interpreter
  return *types;
}

py::object NewType(const char* qualified, const char* doc, const py::object& bases) {
  PyObject* type = PyErr_NewExceptionWithDoc(qualified, doc, bases.ptr(), nullptr);
  if (type == nullptr) throw py::error_already_set();
  return py::reinterpret_steal<py::object>(type);
}

std::string TypeName(const py::handle& value) {
  return py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>();
}

// value as a C-contiguous float64 numpy array, refusing what is not real numbers.
py::array_t<double> RealArray(const py::handle& value, const char* argument) {
  py::module_ numpy = py::module_::import("numpy");
  py::array array;
  try {
    array = numpy.attr("asarray")(value);
  } catch (const py::error_already_set& e) {
    throw InputError(std::string(argument) + ": expected an array of numbers, got a " +
                     TypeName(value) + " (" + e.what() + ")");
  }
  const char kind = array.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw InputError(std::string(argument) + ": expected an array of real numbers, got dtype " +
                     py::str(array.dtype()).cast<std::string>());
  }
  return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
}

}  // namespace

const ErrorTypes& Errors() { return MutableErrors(); }

void RegisterErrors(py::module_& m) {
  ErrorTypes& t = MutableErrors();
  // A ValueError, so that `except ValueError` catches every error of sddt with its C++ message.
  t.error = NewType("sddt.Error",
                    "Base of every error sddt raises on purpose (a ValueError), with the C++ "
                    "message: a model whose weights overflow, a fit that failed, ...",
                    py::reinterpret_borrow<py::object>(PyExc_ValueError));
  t.input_error = NewType(
      "sddt.InputError",
      "Bad or unreadable input: the message names the file, the line, the argument or the field "
      "and what was expected.",
      py::make_tuple(t.error));
  t.inadmissible = NewType(
      "sddt.InadmissibleSketch",
      "A sketch that is not a simple closed curve. .report is the validate report (a dict, as "
      "sddt.validate returns it), or None when the error came from elsewhere.",
      py::make_tuple(t.input_error));
  t.inadmissible.attr("report") = py::none();
  t.poor_fit_warning = NewType(
      "sddt.PoorFitWarning",
      "A fit whose verdict is poor (H above the tolerance, a folded or zig-zag cycle): the model "
      "is returned, summary['verdict_reasons'] says why.",
      py::make_tuple(py::reinterpret_borrow<py::object>(PyExc_UserWarning)));
  m.attr("Error") = t.error;
  m.attr("InputError") = t.input_error;
  m.attr("InadmissibleSketch") = t.inadmissible;
  m.attr("PoorFitWarning") = t.poor_fit_warning;
  // C++ errors become these types with the C++ message; the most derived first.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InadmissibleSketch& e) {
      PyErr_SetString(Errors().inadmissible.ptr(), e.what());
    } catch (const InputError& e) {
      PyErr_SetString(Errors().input_error.ptr(), e.what());
    } catch (const Error& e) {
      PyErr_SetString(Errors().error.ptr(), e.what());
    }
  });
}

void RaiseInadmissible(const std::string& message, const py::object& report) {
  py::object error = Errors().inadmissible(message);
  error.attr("report") = report;
  PyErr_SetObject(Errors().inadmissible.ptr(), error.ptr());
  throw py::error_already_set();
}

Eigen::MatrixXd PointsArgument(const py::handle& value, const char* argument, int cols,
                               int min_rows) {
  const py::array_t<double> array = RealArray(value, argument);
  if (array.ndim() != 2 || array.shape(1) != cols) {
    std::string shape = "(";
    for (py::ssize_t d = 0; d < array.ndim(); ++d)
      shape += (d ? ", " : "") + std::to_string(array.shape(d));
    shape += array.ndim() == 1 ? ",)" : ")";
    throw InputError(std::string(argument) + ": expected an (N, " + std::to_string(cols) +
                     ") array, got shape " + shape);
  }
  if (array.shape(0) < min_rows) {
    throw InputError(std::string(argument) + ": expected at least " + std::to_string(min_rows) +
                     " row(s), got " + std::to_string(array.shape(0)));
  }
  // A C-contiguous (N, cols) array is a column-major cols x N matrix, byte for byte.
  return Eigen::Map<const Eigen::MatrixXd>(array.data(), cols, array.shape(0));
}

Eigen::VectorXd VectorArgument(const py::handle& value, const char* argument) {
  const py::array_t<double> array = RealArray(value, argument);
  if (array.ndim() != 1) {
    throw InputError(std::string(argument) + ": expected a one-dimensional array, got " +
                     std::to_string(array.ndim()) + " dimensions");
  }
  return Eigen::Map<const Eigen::VectorXd>(array.data(), array.shape(0));
}

Eigen::Isometry3d PoseArgument(const py::handle& value, const char* argument) {
  const py::array_t<double> array = RealArray(value, argument);
  if (array.ndim() != 2 || array.shape(0) != 4 || array.shape(1) != 4)
    throw InputError(std::string(argument) + ": expected a 4 x 4 transform");
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = array.at(r, c);
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if (!M.allFinite() || (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-9 ||
      R.determinant() < 0 || (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-12) {
    throw InputError(std::string(argument) +
                     ": expected a rigid transform [[R, t], [0, 0, 0, 1]] with R a rotation");
  }
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.matrix() = M;
  return X;
}

bool IsPathArgument(const py::handle& value) {
  return py::isinstance<py::str>(value) ||
         py::isinstance(value, py::module_::import("os").attr("PathLike"));
}

std::string PathArgument(const py::handle& value) {
  return py::str(py::module_::import("os").attr("fspath")(value)).cast<std::string>();
}

py::array_t<double> RowsArray(const Eigen::Ref<const Eigen::MatrixXd>& columns) {
  py::array_t<double> array({static_cast<py::ssize_t>(columns.cols()),
                             static_cast<py::ssize_t>(columns.rows())});
  double* out = array.mutable_data();
  for (Eigen::Index k = 0; k < columns.cols(); ++k)
    for (Eigen::Index r = 0; r < columns.rows(); ++r) *out++ = columns(r, k);
  return array;
}

py::array_t<double> PoseArray(const Eigen::Isometry3d& X) {
  const Eigen::Matrix4d M = X.matrix();
  return RowsArray(M.transpose());
}

py::object JsonToPython(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

std::string PythonToJson(const py::handle& value) {
  // numpy arrays and scalars become lists and numbers.
  py::object json = py::module_::import("json");
  py::cpp_function fallback([](py::object v) -> py::object {
    if (py::hasattr(v, "tolist")) return v.attr("tolist")();
    throw py::type_error("not JSON serialisable: " + TypeName(v));
  });
  return json.attr("dumps")(value, py::arg("default") = fallback).cast<std::string>();
}

SketchArgument ToSketchArgument(const py::handle& value, const char* argument) {
  if (py::isinstance<SketchArgument>(value)) return value.cast<SketchArgument>();
  SketchArgument sketch;
  sketch.input.kind = "sketch";
  // A list of strokes: its first element is itself a list of points.
  const bool strokes = (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) &&
                       py::len(value) > 0 &&
                       py::module_::import("numpy").attr("ndim")(value[py::int_(0)]).cast<int>() ==
                           2;
  if (!strokes) {
    sketch.input.points = PointsArgument(value, argument, 2);
    return sketch;
  }
  std::vector<Eigen::MatrixXd> parts;
  Eigen::Index total = 0;
  const py::sequence sequence = py::reinterpret_borrow<py::sequence>(value);
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    const std::string name = std::string(argument) + "[" + std::to_string(i) + "]";
    parts.push_back(PointsArgument(sequence[i], name.c_str(), 2));
    total += parts.back().cols();
  }
  sketch.input.points.resize(2, total);
  Eigen::Index at = 0;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) sketch.input.stroke_starts.push_back(static_cast<int>(at));
    sketch.input.points.middleCols(at, parts[i].cols()) = parts[i];
    at += parts[i].cols();
  }
  sketch.input.notes.push_back("read " + std::to_string(parts.size()) + " strokes from " +
                               argument);
  return sketch;
}

AdmissibilityOptions AdmissibilityArgument(double max_gap, const py::handle& repair) {
  AdmissibilityOptions options;
  options.max_gap_fraction = max_gap;
  if (py::isinstance<py::bool_>(repair)) {
    options.repair.enabled = repair.cast<bool>();
  } else if (py::isinstance<py::dict>(repair)) {
    StrokeRepairOptions& r = options.repair;
    const std::pair<const char*, double*> fields[] = {
        {"loop_span", &r.loop_span},   {"loop_area", &r.loop_area},
        {"spike", &r.spike_length},    {"hesitation", &r.hesitation_radius},
        {"closing", &r.closing_fraction}, {"stroke_gap", &r.stroke_gap},
        {"jitter_quanta", &r.jitter_quanta}, {"jitter_min", &r.jitter_min}};
    for (const auto& item : py::reinterpret_borrow<py::dict>(repair)) {
      const std::string key = py::str(item.first).cast<std::string>();
      if (key == "smooth_jitter") {
        // Python's bool or numpy's (np.True_ is not a Python bool).
        const bool is_bool = py::isinstance<py::bool_>(item.second) ||
                             py::isinstance(item.second, py::module_::import("numpy").attr("bool_"));
        if (!is_bool) throw InputError("repair['smooth_jitter']: expected True or False");
        r.smooth_jitter = PyObject_IsTrue(item.second.ptr()) == 1;
        continue;
      }
      double* field = nullptr;
      for (const auto& [name, target] : fields)
        if (key == name) field = target;
      if (field == nullptr) {
        throw InputError("repair: unknown key '" + key +
                         "' (expected loop_span, loop_area, spike, hesitation, closing, "
                         "stroke_gap, smooth_jitter, jitter_quanta, jitter_min)");
      }
      try {
        *field = item.second.cast<double>();
      } catch (const py::cast_error&) {
        throw InputError("repair['" + key + "']: expected a number");
      }
    }
  } else {
    throw InputError("repair: expected True, False or a dict of thresholds, got a " +
                     TypeName(repair));
  }
  std::string why;
  if (!options.IsValid(&why)) throw InputError("validate options: " + why);
  return options;
}

py::object ReportToPython(const AdmissibilityReport& report, const SketchArgument& sketch) {
  // What `sddt validate --json` prints: the reader's notes first among the warnings.
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(report.ToJson());
  nlohmann::ordered_json warnings = nlohmann::ordered_json::array();
  for (const std::string& note : sketch.input.notes) warnings.push_back(note);
  for (const auto& warning : j["warnings"]) warnings.push_back(warning);
  j["warnings"] = warnings;
  j["source"] = sketch.source;
  j["input"] = sketch.input.kind;
  return JsonToPython(j.dump());
}

}  // namespace sddt::python
