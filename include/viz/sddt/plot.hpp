#pragma once
// The paper's figures for any model, the learned cycle seen through the scene camera, and the
// interactive sketch window. Rendering uses OpenCV inside the library; this header speaks Eigen.
//
// Colours (the legend of every figure): base cycle blue, target sketch green, learned cycle red,
// limit cycle in the field plot black, transport lines grey. The surface plane is drawn with the
// sketch coordinate a to the right and b up, equal aspect, so a sketch looks as it was drawn.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sddt/fit.hpp"
#include "sddt/model.hpp"
#include "sddt/projector.hpp"

namespace sddt {

// An 8-bit colour image, row-major, 3 bytes per pixel in OpenCV's order (blue, green, red).
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> bgr;

  Image() = default;
  Image(int w, int h, std::uint8_t grey = 255)
      : width(w), height(h), bgr(static_cast<std::size_t>(w) * h * 3, grey) {}
  bool Empty() const { return width <= 0 || height <= 0; }
  // (red, green, blue) of pixel column x, row y (no bounds check beyond an assert-free clamp).
  Eigen::Vector3i Rgb(int x, int y) const;
};

// Reads any image OpenCV reads (PNG, JPEG, ...); throws sddt::InputError naming the file.
Image ReadImage(const std::string& path);
// Writes a PNG (or any format OpenCV infers from the extension) through a temporary file renamed
// into place; throws sddt::InputError when it cannot be written.
void WriteImage(const Image& image, const std::string& path);

enum class PlotKind { kCycles, kField, kTransport, kCircles, kTrajectories, kAll };
const char* ToString(PlotKind kind);
// "cycles" | "field" | "transport" | "circles" | "trajectories" | "all"; throws sddt::InputError.
PlotKind PlotKindFromString(const std::string& name);

struct PlotOptions {
  PlotKind kind = PlotKind::kCycles;
  int width = 900, height = 900;  // pixels of the whole figure (>= 200 each)
  int cycle_samples = 720;        // points of each drawn closed curve
  int field_arrows = 25;          // arrows along the longer side of the field plot
  int transport_lines = 48;       // base-cycle points joined to their images
  // Radii of the `circles` plot relative to the base radius.
  std::vector<double> circle_radii = {0.1, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0};
  int trajectory_starts = 8;        // 3D rollouts of the `trajectories` plot
  double trajectory_periods = 3.0;  // their duration in periods of the cycle
  std::uint64_t seed = 0;           // of the rollout starts
  std::string title;  // optional: the `all` sheet's header, or the `cycles` figure's title
  bool legend = true;  // cycles figure: false drops the legend and puts H in the title

  bool IsValid(std::string* why) const;
};

// Where a panel of a figure put things: the pixel (column, row, sub-pixel) of a surface-frame
// point p_S is origin + pixels_per_unit * (view.row(0) p_S, -view.row(1) p_S), so tests and
// callers can find any geometry in the image.
struct PlotPanel {
  std::string title;
  Eigen::Matrix<double, 2, 3> view = (Eigen::Matrix<double, 2, 3>() << 1, 0, 0, 0, 0, 1).finished();
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  double pixels_per_unit = 1.0;
  Eigen::Vector4i rect = Eigen::Vector4i::Zero();    // x, y, width, height of the plot area
  Eigen::Vector4i legend = Eigen::Vector4i::Zero();  // the legend box (x, y, w, h); 0: none

  // Is the pixel inside the legend box (grown by `margin` pixels)?
  bool InLegend(const Eigen::Vector2d& px, double margin = 3.0) const {
    return legend[2] > 0 && px.x() >= legend[0] - margin && px.y() >= legend[1] - margin &&
           px.x() <= legend[0] + legend[2] + margin && px.y() <= legend[1] + legend[3] + margin;
  }

  Eigen::Vector2d ToPixel(const Eigen::Vector3d& p_S) const;
  // A sketch point (a, b) = surface point (a, 0, b).
  Eigen::Vector2d SketchToPixel(const Eigen::Vector2d& ab) const {
    return ToPixel(Eigen::Vector3d(ab.x(), 0.0, ab.y()));
  }
};

struct Plot {
  Image image;
  std::vector<PlotPanel> panels;  // in drawing order; `all` lists every panel of the sheet
};

// Renders one figure. `sketch` (sketch units, may have no columns) is the target shape; without
// it the cycles plot shows base and learned cycle only and no Hausdorff distance. Throws
// sddt::InputError for invalid options or an invalid model.
Plot RenderPlot(const Model& model, const Eigen::Matrix2Xd& sketch, const PlotOptions& options);

// An arm's run (what `sddt execute` writes; sddt/execute.hpp), as plain data, for the robot figure.
struct RobotRun {
  std::vector<std::string> joint_names;
  Eigen::VectorXd time_s;       // time from start of each point
  Eigen::MatrixXd positions;    // joints x points
  Eigen::VectorXd q_min, q_max;  // the joints' position limits
  Eigen::Matrix3Xd tool_path_W = Eigen::Matrix3Xd(3, 0);  // the tool point at each time, world
  // The arm drawn as polylines through its frame origins (world, base to tool) at a few times.
  std::vector<Eigen::Matrix3Xd> arm_W;
  std::vector<double> arm_times_s;
};

// `sddt plot --kind robot`: four panels in a 2 x 2 grid: the arm at the instants of run.arm_W with
// the tool path and the learned cycle, seen from the side (world x, z) and from above (world x,
// y); the tool path over the sketch (green) and the learned cycle (red) on the surface (sketch
// coordinates); every joint's position over time, in its range (0 its lower, 1 its upper limit,
// both drawn). The tool path is orange, the arm grey (darker later). Throws sddt::InputError for
// invalid options or a run whose sizes disagree.
Plot RenderRobotPlot(const Model& model, const Eigen::Matrix2Xd& sketch, const RobotRun& run,
                     const PlotOptions& options);

struct OverlayOptions {
  int cycle_samples = 720;
  double rollout_periods = 2.0;  // one rollout from a start off the surface, 0: none
  bool draw_sketch = true;       // the scene's pixels (the user's stroke) in green
  // An executed tool path (world; `sddt execute`), drawn in orange instead of the rollout when
  // it has points.
  Eigen::Matrix3Xd tool_path_W = Eigen::Matrix3Xd(3, 0);
  bool IsValid(std::string* why) const;
};

// The learned cycle (red) and a rollout (orange) projected into the scene's camera image with
// cv::projectPoints (distortion included) over the user's sketch (green), on `background` (the
// camera's size) or a neutral grey image. Points behind the camera are left out.
Image RenderOverlay(const Model& model, const Scene& scene, const std::optional<Image>& background,
                    const OverlayOptions& options = {});

// The interactive sketch window (OpenCV highgui): draw a closed stroke on the camera image, Enter
// projects it onto the scene's plane, validates and fits it, `s` saves sketch.csv and model.json
// into output_dir, `r` restarts, Esc (or closing the window) quits.
struct SketchWindowOptions {
  Scene scene;                 // camera and plane (its pixels are ignored)
  std::optional<Image> image;  // background, the camera's size; none: neutral grey
  std::string output_dir = ".";
  std::string window_name = "sddt sketch";
  FitOptions fit;  // the CLI keeps it short (a small network, max 20 s)
  int max_display_width = 1280, max_display_height = 900;  // larger images are shown scaled
  bool verbose = true;  // status changes on stdout (the xdotool test waits for them)
  bool IsValid(std::string* why) const;
};
// Returns the exit code (0 after Esc). Throws sddt::Error when no window can be opened.
int RunSketchWindow(const SketchWindowOptions& options);

}  // namespace sddt
