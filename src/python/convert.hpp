#pragma once
// What every binding of the Python module shares: numpy arrays in and out (checked, named in
// messages), the module's exception types, JSON text to Python objects, and the sketch argument
// every function that takes a sketch accepts.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "sddt/admissibility.hpp"
#include "sddt/sketch_input.hpp"

namespace sddt::python {

namespace py = pybind11;

// sddt.Error (base of all), sddt.InputError (also a ValueError), sddt.InadmissibleSketch (an
// InputError carrying .report), sddt.PoorFitWarning; created once by RegisterErrors.
struct ErrorTypes {
  py::object error, input_error, inadmissible, poor_fit_warning;
};
const ErrorTypes& Errors();
void RegisterErrors(py::module_& m);
// Raises sddt.InadmissibleSketch(message) with its .report set (throws py::error_already_set).
[[noreturn]] void RaiseInadmissible(const std::string& message, const py::object& report);

// An (N, cols) array of real numbers (any integer or floating dtype; lists of lists too) as the
// columns of a cols x N matrix. Throws sddt::InputError naming `argument` for another dtype, number
// of dimensions or column count, or fewer than `min_rows` rows.
Eigen::MatrixXd PointsArgument(const py::handle& value, const char* argument, int cols,
                               int min_rows = 1);
// An (n,) array of real numbers.
Eigen::VectorXd VectorArgument(const py::handle& value, const char* argument);
// A 4 x 4 rigid transform.
Eigen::Isometry3d PoseArgument(const py::handle& value, const char* argument);

// Whether a value is a file path (a str or an os.PathLike), and its text (os.fspath).
bool IsPathArgument(const py::handle& value);
std::string PathArgument(const py::handle& value);

// The columns of a matrix as an (N, rows) float64 array (a copy the array owns).
py::array_t<double> RowsArray(const Eigen::Ref<const Eigen::MatrixXd>& columns);
py::array_t<double> PoseArray(const Eigen::Isometry3d& X);

// JSON text (nlohmann's dump) as Python objects through the json module: dicts keep the order.
py::object JsonToPython(const std::string& text);
// Python objects (dicts, lists, numbers, strings, numpy arrays as lists) as JSON text.
std::string PythonToJson(const py::handle& value);

// A sketch argument: a Sketch from read_sketch (its points, strokes, surface frame, source), an
// (N, 2) array of points, or a list of (N_i, 2) arrays (strokes drawn with the pen lifted).
struct SketchArgument {
  SketchInput input;
  std::string source = "<array>";  // the file for a Sketch read from one
};
SketchArgument ToSketchArgument(const py::handle& value, const char* argument = "sketch");

// The admissibility options of validate and fit: max_gap, and repair = True (the defaults),
// False (off, the strict check) or a dict of thresholds {"loop_span", "loop_area", "spike",
// "hesitation", "closing", "stroke_gap", "jitter_quanta", "jitter_min"} and the bool
// "smooth_jitter". Throws sddt::InputError naming a key it does not know.
AdmissibilityOptions AdmissibilityArgument(double max_gap, const py::handle& repair);

// The report of `sddt validate --json` for this input: the same dict, source and input kind.
py::object ReportToPython(const AdmissibilityReport& report, const SketchArgument& sketch);

}  // namespace sddt::python
