// sddt.Sketch, read_sketch, validate, project, extract: the sketch-in half of the module.
#include <filesystem>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "sddt/camera.hpp"
#include "sddt/error.hpp"
#include "sddt/input_file.hpp"
#include "sddt/projector.hpp"
#include "sddt/silhouette.hpp"

namespace sddt::python {
namespace {

// The scene JSON object the projector reads, from any of project()'s forms.
py::dict SceneDict(const py::handle& scene_or_camera, std::string* name, std::string* base_dir) {
  if (py::isinstance<py::dict>(scene_or_camera)) {
    *name = "<scene dict>";
    *base_dir = ".";
    return py::dict(py::reinterpret_borrow<py::dict>(scene_or_camera));  // a shallow copy
  }
  if (!IsPathArgument(scene_or_camera)) {
    throw InputError("scene_or_camera: expected a scene or camera file path or a scene dict");
  }
  const std::string path = PathArgument(scene_or_camera);
  *name = path;
  const std::string dir = std::filesystem::path(path).parent_path().string();
  *base_dir = dir.empty() ? "." : dir;
  // A JSON object that names a camera is a scene (its pixels may come from the arguments);
  // anything else is a camera file (JSON, ROS YAML, OpenCV YAML/XML) read by the scene's
  // "camera_file".
  const std::string text = ReadInputFile(path, InputFileKind::kScene);
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '{') {
    py::object parsed;
    try {
      parsed = JsonToPython(text);
    } catch (const py::error_already_set& e) {
      throw InputError(path + ": not valid JSON: " + e.what());
    }
    if (py::isinstance<py::dict>(parsed)) {
      py::dict d = parsed.cast<py::dict>();
      if (d.contains("camera_file") || (d.contains("camera") && d.contains("pixels")) ||
          d.contains("plane"))
        return d;
    }
  }
  py::dict d;
  d["camera_file"] = std::filesystem::path(path).filename().string();
  return d;
}

py::dict Project(const py::handle& scene_or_camera, const py::object& pixels,
                 const py::object& depth, const std::string& depth_kind, const py::object& plane,
                 const py::object& camera_pose) {
  std::string name, base_dir;
  py::dict scene = SceneDict(scene_or_camera, &name, &base_dir);
  if (!pixels.is_none()) {
    scene["pixels"] = RowsArray(PointsArgument(pixels, "pixels", 2)).attr("tolist")();
  }
  if (!plane.is_none()) {
    if (!py::isinstance<py::dict>(plane))
      throw InputError("plane: expected a dict {'point': [x, y, z], 'normal': [x, y, z]}");
    scene["plane"] = plane;
  }
  if (!camera_pose.is_none()) {
    scene["T_world_camera"] = PoseArray(PoseArgument(camera_pose, "camera_pose")).attr("tolist")();
    if (scene.contains("camera")) {
      py::dict camera(scene["camera"]);
      camera["T_world_camera"] = scene["T_world_camera"];
      scene["camera"] = camera;
      scene.attr("pop")("T_world_camera");
    }
  }
  DepthMode mode = DepthMode::kPlane;
  if (py::isinstance<py::str>(depth)) {
    mode = ParseDepthMode(depth.cast<std::string>());
  } else {
    const Eigen::VectorXd values = VectorArgument(depth, "depth");
    if (depth_kind != "z" && depth_kind != "range")
      throw InputError("depth_kind: expected 'z' or 'range', got '" + depth_kind + "'");
    mode = depth_kind == "z" ? DepthMode::kZ : DepthMode::kRange;
    scene[depth_kind == "z" ? "depth_z" : "range"] =
        py::array_t<double>(values.size(), values.data()).attr("tolist")();
  }
  if (!scene.contains("pixels")) {
    throw InputError(name + ": no pixels: pass pixels=, or a scene with \"pixels\"");
  }
  const Scene parsed = ReadSceneText(PythonToJson(scene), name, base_dir);
  Projection projection;
  {
    py::gil_scoped_release release;
    projection = ProjectPixels(parsed, mode);
  }
  py::dict out;
  out["surface_points"] = RowsArray(projection.surface_points);
  out["world_points"] = RowsArray(projection.p_W);
  out["X_WS"] = PoseArray(projection.X_WS);
  py::dict surface;
  surface["point"] = RowsArray(projection.plane.point).attr("reshape")(3);
  surface["normal"] = RowsArray(projection.plane.normal).attr("reshape")(3);
  out["plane"] = surface;
  out["plane_was_fitted"] = projection.plane_was_fitted;
  out["max_distance_to_plane"] = projection.max_distance_to_plane;
  out["depth"] = DepthModeName(mode);
  return out;
}

py::dict Extract(const py::handle& image, const py::object& threshold, bool invert, bool alpha,
                 double smooth, int close, int open, bool largest) {
  SilhouetteOptions options;
  if (!threshold.is_none()) options.threshold = threshold.cast<int>();
  options.invert = invert;
  options.use_alpha = alpha;
  options.smooth_sigma = smooth;
  options.close_radius = close;
  options.open_radius = open;
  options.accept_largest = largest;
  Outline outline;
  std::string source;
  if (IsPathArgument(image)) {
    source = PathArgument(image);
    py::gil_scoped_release release;
    outline = ExtractSilhouette(source, options);
  } else {
    if (!py::isinstance<py::array>(image))
      throw InputError("image: expected a file path or a numpy uint8 array");
    py::array array = py::reinterpret_borrow<py::array>(image);
    if (array.dtype().kind() != 'u' || array.dtype().itemsize() != 1) {
      throw InputError("image: expected a uint8 array (H, W), (H, W, 1..4), got dtype " +
                       py::str(array.dtype()).cast<std::string>());
    }
    if (array.ndim() != 2 && array.ndim() != 3) {
      throw InputError("image: expected an (H, W) or (H, W, C) array, got " +
                       std::to_string(array.ndim()) + " dimensions");
    }
    const py::array_t<std::uint8_t, py::array::c_style> pixels =
        py::array_t<std::uint8_t, py::array::c_style>::ensure(array);
    ImageBuffer buffer;
    buffer.data = pixels.data();
    buffer.height = static_cast<int>(pixels.shape(0));
    buffer.width = static_cast<int>(pixels.shape(1));
    buffer.channels = pixels.ndim() == 3 ? static_cast<int>(pixels.shape(2)) : 1;
    buffer.name = "image array";
    source = "<array>";
    py::gil_scoped_release release;
    outline = ExtractSilhouette(buffer, options);
  }
  py::dict out;
  out["points"] = RowsArray(outline.points);
  out["area"] = outline.area;
  out["holes"] = outline.holes;
  out["shape_areas"] = outline.shape_areas;
  out["mask_source"] = outline.mask_source;
  out["threshold"] = outline.threshold;
  out["width"] = outline.width;
  out["height"] = outline.height;
  out["source"] = source;
  return out;
}

}  // namespace

void RegisterSketch(py::module_& m) {
  py::class_<SketchArgument>(m, "Sketch", R"(A sketch read by read_sketch: surface-frame points and where they came from.

Attributes:
    points: (N, 2) float64 array, the sketch in its own units, in drawing order.
    kind: "sketch" (a CSV or JSON file), "scene" (pixels projected onto a surface) or "image"
        (a silhouette outlined).
    X_WS: (4, 4) pose of the surface frame in the world (identity unless a scene).
    notes: what the reader did (duplicates removed, outline extracted, pixels projected).
    stroke_starts: where each stroke after the first begins (a sketch drawn in several strokes).
    source: the file it was read from.

Any function that takes a sketch also takes an (N, 2) array or a list of (N_i, 2) strokes.)")
      .def_property_readonly("points", [](const SketchArgument& s) { return RowsArray(s.input.points); })
      .def_property_readonly("kind", [](const SketchArgument& s) { return s.input.kind; })
      .def_property_readonly("X_WS", [](const SketchArgument& s) { return PoseArray(s.input.X_WS); })
      .def_property_readonly("notes", [](const SketchArgument& s) { return s.input.notes; })
      .def_property_readonly("stroke_starts",
                             [](const SketchArgument& s) { return s.input.stroke_starts; })
      .def_property_readonly("source", [](const SketchArgument& s) { return s.source; })
      .def("__len__", [](const SketchArgument& s) { return s.input.points.cols(); })
      .def("__repr__", [](const SketchArgument& s) {
        return "<sddt.Sketch " + s.input.kind + " '" + s.source + "': " +
               std::to_string(s.input.points.cols()) + " points" +
               (s.input.stroke_starts.empty()
                    ? std::string()
                    : ", " + std::to_string(s.input.stroke_starts.size() + 1) + " strokes") +
               ">";
      });

  m.def(
      "read_sketch",
      [](const py::object& path, const std::string& depth) {
        SketchArgument sketch;
        sketch.source = PathArgument(path);
        const DepthMode mode = ParseDepthMode(depth);
        py::gil_scoped_release release;
        sketch.input = LoadSketchInput(sketch.source, mode);
        return sketch;
      },
      py::arg("path"), py::arg("depth") = "plane",
      R"(Reads a sketch from a file, as `sddt fit` does.

Args:
    path: a sketch (CSV "x,y" rows, JSON {"points": [[x, y], ...]} or {"strokes": [...]}), a
        scene JSON (camera, plane and pixels: projected onto the surface first) or a silhouette
        image (PNG, JPG, ...: outlined first).
    depth: for a scene, how pixels get depth: "plane" (ray-plane), "z" or "range" (the scene's
        per-pixel depth_z / range arrays).

Returns:
    A Sketch (its .points is an (N, 2) array).

Raises:
    sddt.InputError naming the file (and line) when it cannot be read.)");

  m.def(
      "validate",
      [](const py::object& sketch, double max_gap, double corner_angle, double neck,
         const py::object& repair) {
        const SketchArgument input = ToSketchArgument(sketch);
        AdmissibilityOptions options = AdmissibilityArgument(max_gap, repair);
        options.corner_angle_deg = corner_angle;
        options.neck_fraction = neck;
        std::string why;
        if (!options.IsValid(&why)) throw InputError("validate options: " + why);
        AdmissibilityReport report;
        {
          py::gil_scoped_release release;
          report = CheckAdmissibility(input.input.points, options, input.input.stroke_starts);
        }
        return ReportToPython(report, input);
      },
      py::arg("sketch"), py::kw_only(), py::arg("max_gap") = 0.05,
      py::arg("corner_angle") = 60.0, py::arg("neck") = 0.02, py::arg("repair") = true,
      R"(Is the sketch a simple closed curve the fit can reach (after the hand-drawing repairs)?

Args:
    sketch: a Sketch, an (N, 2) array or a list of (N_i, 2) strokes.
    max_gap: largest gap between the last and the first point closed automatically, as a
        fraction of the perimeter (sddt validate --max-gap).
    corner_angle: turning (degrees) above which a corner is reported as sharp.
    neck: report a narrow neck where the curve comes within this fraction of its size of itself.
    repair: True (the default thresholds), False (the strict check, --no-repair) or a dict of
        thresholds {"loop_span", "loop_area", "spike", "hesitation", "closing", "stroke_gap",
        "jitter_quanta", "jitter_min"} (as the --repair-* options) and "smooth_jitter" (bool,
        False as --no-smooth-jitter).

Returns:
    The report dict of `sddt validate --json`: "admissible", "closed", "gap", "simple",
    "crossings" (each with "point" and "segments"), "orientation", "points", "area",
    "perimeter", "warnings", "errors", "repairs", "source", "input". An inadmissible sketch is
    a report with admissible False, not an exception.)");

  m.def("project", &Project, py::arg("scene_or_camera"), py::arg("pixels") = py::none(),
        py::kw_only(), py::arg("depth") = "plane", py::arg("depth_kind") = "z",
        py::arg("plane") = py::none(), py::arg("camera_pose") = py::none(),
        R"(Ray-plane projection of sketched pixels onto the surface, for any camera pose and lens.

Args:
    scene_or_camera: a scene JSON file or dict ({"camera" or "camera_file", "plane", "pixels",
        ...}, as `sddt project` reads), or a camera file (scene JSON camera, ROS camera_info
        YAML, OpenCV YAML/XML) used with pixels= and plane= or a depth array.
    pixels: (N, 2) pixels (u right, v down); replace the scene's.
    depth: "plane" (intersect each ray with the plane), "z" or "range" (the scene's per-pixel
        arrays), or an (N,) array of per-pixel depths: z-depth, or ranges with depth_kind="range".
    plane: {"point": [x, y, z], "normal": [x, y, z]} in the world; replaces the scene's.
    camera_pose: (4, 4) T_world_camera; replaces the scene's or camera file's pose.

Returns:
    dict: "surface_points" (N, 2) sketch coordinates in the surface frame (the surface is its
    x,z-plane), "world_points" (N, 3), "X_WS" (4, 4), "plane", "plane_was_fitted",
    "max_distance_to_plane", "depth".)");

  m.def("extract", &Extract, py::arg("image"), py::kw_only(), py::arg("threshold") = py::none(),
        py::arg("invert") = false, py::arg("alpha") = false, py::arg("smooth") = 0.0,
        py::arg("close") = 0, py::arg("open") = 0, py::arg("largest") = false,
        R"(The outer boundary of the largest shape of a silhouette image.

Args:
    image: an image file path, or a uint8 array (H, W) grey, (H, W, 2) grey + alpha,
        (H, W, 3) RGB or (H, W, 4) RGBA, rows top to bottom.
    threshold: 0..255; default Otsu's (luminance) or 127 (alpha).
    invert: a light shape on dark ground (or a transparent shape).
    alpha: require and use the alpha channel.
    smooth: Gaussian smoothing along the outline, pixels.
    close, open: morphological closing / opening radii, pixels.
    largest: take the largest shape even when others are of comparable size.

Returns:
    dict: "points" (N, 2) counter-clockwise in pixels with y up (x = column,
    y = height - 1 - row), "area", "holes", "shape_areas", "mask_source", "threshold",
    "width", "height", "source".)");
}

}  // namespace sddt::python
