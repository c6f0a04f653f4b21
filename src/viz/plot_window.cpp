// The interactive sketch window (OpenCV highgui): draw, check live, project, fit, overlay, save.
// The GUI runs on the calling thread; the fit runs on a worker thread so the window stays
// responsive and shows the fit's progress.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include "plot_internal.hpp"
#include "sddt/admissibility.hpp"
#include "sddt/error.hpp"
#include "sddt/plot.hpp"
#include "sddt/sketch.hpp"

namespace sddt {

bool SketchWindowOptions::IsValid(std::string* why) const {
  std::string camera_why;
  if (!scene.camera.IsValid(&camera_why)) {
    if (why) *why = "invalid camera: " + camera_why;
    return false;
  }
  if (!scene.plane) {
    if (why) *why = "the scene has no plane to project the stroke onto";
    return false;
  }
  if (image && (image->width != scene.camera.width || image->height != scene.camera.height)) {
    if (why)
      *why = "the image is " + std::to_string(image->width) + "x" + std::to_string(image->height) +
             " but the camera is " + std::to_string(scene.camera.width) + "x" +
             std::to_string(scene.camera.height);
    return false;
  }
  if (max_display_width < 200 || max_display_height < 200) {
    if (why) *why = "the display limits must be >= 200 pixels";
    return false;
  }
  return fit.IsValid(why);
}

namespace {

using Clock = std::chrono::steady_clock;

enum class Phase { kDrawing, kFitting, kFitted };

// Shared with the fit thread (everything under `mutex`).
struct FitJob {
  std::mutex mutex;
  std::string progress;
  bool stop = false;  // Esc while fitting: the progress callback tells the fit to stop
  bool done = false;
  std::optional<Model> model;
  FitSummary summary;
  std::string error;
};

struct WindowState {
  const SketchWindowOptions* options = nullptr;
  double scale = 1.0;               // display pixels per image pixel
  std::vector<cv::Point2d> stroke;  // image pixels
  bool pressed = false, dirty = false;
  Clock::time_point last_check{};
  std::optional<AdmissibilityReport> check;  // of the stroke's pixels
  Phase phase = Phase::kDrawing;
  std::string message;  // overrides the status line until the stroke changes
  // After Enter: the projected sketch, and after the fit the model and its overlay.
  Eigen::Matrix2Xd sketch;
  std::optional<SurfaceSketch> surface;  // the validated sketch the fit takes
  std::shared_ptr<FitJob> job;
  std::thread worker;
  std::optional<Model> model;
  FitSummary summary;
  cv::Mat overlay;

  void Restart() {
    stroke.clear();
    pressed = false;
    dirty = true;
    check.reset();
    phase = Phase::kDrawing;
    message.clear();
    sketch.resize(2, 0);
    surface.reset();
    model.reset();
    overlay.release();
    // Never called while a fit runs (the keys and the mouse are ignored then).
  }
};

void Say(const WindowState& s, const std::string& line) {
  if (s.options->verbose) std::cout << "sketch: " << line << std::endl;
}

void OnMouse(int event, int x, int y, int flags, void* data) {
  auto& s = *static_cast<WindowState*>(data);
  if (s.phase == Phase::kFitting) return;
  const cv::Point2d p(x / s.scale, y / s.scale);
  const int w = s.options->scene.camera.width, h = s.options->scene.camera.height;
  const bool inside = p.x >= 0 && p.y >= 0 && p.x <= w - 1 && p.y <= h - 1;
  if (event == cv::EVENT_LBUTTONDOWN && inside) {
    s.Restart();
    s.pressed = true;
    s.stroke.push_back(p);
  } else if (event == cv::EVENT_MOUSEMOVE && s.pressed && (flags & cv::EVENT_FLAG_LBUTTON)) {
    const cv::Point2d clamped(std::clamp(p.x, 0.0, w - 1.0), std::clamp(p.y, 0.0, h - 1.0));
    const cv::Point2d d = clamped - s.stroke.back();
    if (std::hypot(d.x, d.y) >= 1.5) {
      s.stroke.push_back(clamped);
      s.dirty = true;
    }
  } else if (event == cv::EVENT_LBUTTONUP && s.pressed) {
    s.pressed = false;
    s.dirty = true;
    s.last_check = Clock::time_point{};  // check now
    Say(s, "stroke of " + std::to_string(s.stroke.size()) + " points");
  }
}

Eigen::Matrix2Xd StrokeMatrix(const std::vector<cv::Point2d>& stroke) {
  Eigen::Matrix2Xd m(2, stroke.size());
  for (std::size_t k = 0; k < stroke.size(); ++k) m.col(k) << stroke[k].x, stroke[k].y;
  return m;
}

void UpdateCheck(WindowState& s) {
  if (!s.dirty || s.phase != Phase::kDrawing) return;
  const auto now = Clock::now();
  if (now - s.last_check < std::chrono::milliseconds(120)) return;
  s.last_check = now;
  s.dirty = false;
  if (s.stroke.size() < 3) {
    s.check.reset();
    return;
  }
  s.check = CheckAdmissibility(StrokeMatrix(s.stroke));
}

std::string StatusLine(const WindowState& s) {
  if (!s.message.empty()) return s.message;
  char buf[256];
  switch (s.phase) {
    case Phase::kFitting: {
      std::lock_guard<std::mutex> lock(s.job->mutex);
      return "fitting... " + s.job->progress;
    }
    case Phase::kFitted:
      std::snprintf(buf, sizeof buf,
                    "fitted: Hausdorff %.3g (%.2f%% of bbox) in %.1f s  |  s: save, r: restart",
                    s.summary.hausdorff, 100 * s.summary.hausdorff_normalised,
                    s.summary.total_time_in_seconds);
      return buf;
    case Phase::kDrawing:
      break;
  }
  if (s.stroke.empty()) return "draw a closed loop with the left mouse button";
  if (s.pressed || !s.check) return "drawing: " + std::to_string(s.stroke.size()) + " points";
  const AdmissibilityReport& r = *s.check;
  std::snprintf(buf, sizeof buf, "%d points, gap %.1f%%%s, %d crossing%s, %d repair%s", r.points,
                100 * r.gap_fraction, r.closed ? "" : " (too large)",
                static_cast<int>(r.crossings.size()), r.crossings.size() == 1 ? "" : "s",
                static_cast<int>(r.repairs.size()), r.repairs.size() == 1 ? "" : "s");
  return std::string(buf) + (r.admissible ? "  |  Enter: fit" : "  |  not admissible: redraw");
}

void StartFit(WindowState& s) {
  if (!s.check || !s.check->admissible) {
    s.message = "cannot fit: the stroke is not a simple closed loop (redraw it)";
    return;
  }
  Scene scene = s.options->scene;
  // The stroke as repaired where it was drawn (pixels: the thresholds are relative to the drawing),
  // then checked again on the surface.
  scene.pixels = s.check->cleaned;
  for (const StrokeRepair& r : s.check->repairs) Say(s, "repaired: " + r.description);
  scene.depth_z.reset();
  scene.range.reset();
  try {
    const Projection projection = ProjectPixels(scene, DepthMode::kPlane);
    const AdmissibilityOptions admissibility;
    const AdmissibilityReport report = CheckAdmissibility(projection.surface_points, admissibility);
    if (!report.admissible) {
      s.message = "cannot fit: the projected sketch is not admissible";
      return;
    }
    s.sketch = report.cleaned;
    s.surface = SurfaceSketch::FromReport(report, projection.X_WS, admissibility);
  } catch (const Error& e) {
    s.message = std::string("cannot project the stroke: ") + e.what();
    return;
  }
  if (s.worker.joinable()) s.worker.join();  // an abandoned fit from before a restart
  s.job = std::make_shared<FitJob>();
  s.phase = Phase::kFitting;
  s.message.clear();
  Say(s, "fit started on " + std::to_string(s.sketch.cols()) + " points");
  FitOptions fit = s.options->fit;
  const double scale = NormaliseSketch(s.sketch).scale;
  const double diagonal = BoundingBoxDiagonal(s.sketch);
  std::shared_ptr<FitJob> job = s.job;
  fit.progress = [job, scale, diagonal](const FitIteration& row) {
    char line[200];
    std::snprintf(line, sizeof line, "iter %d  %s  max distance %.3g (%.2f%% of bbox)  %.1f s",
                  row.iteration, row.stage.c_str(), row.max_distance * scale,
                  100 * row.max_distance * scale / diagonal, row.time_in_seconds);
    std::lock_guard<std::mutex> lock(job->mutex);
    job->progress = line;
    return job->stop ? CallbackReturn::kStop : CallbackReturn::kContinue;
  };
  const SurfaceSketch sketch = *s.surface;
  s.worker = std::thread([job, fit, sketch]() {
    FitSummary summary;
    std::optional<Model> model;
    std::string error;
    try {
      model = Fit(sketch, fit, &summary);
      if (!summary.IsSolutionUsable()) {
        error = "the fit failed: " + summary.message;
        model.reset();
      }
    } catch (const std::exception& e) {
      error = std::string("the fit failed: ") + e.what();
    }
    std::lock_guard<std::mutex> lock(job->mutex);
    job->model = std::move(model);
    job->summary = summary;
    job->error = error;
    job->done = true;
  });
}

void PollFit(WindowState& s, const cv::Mat& background) {
  if (s.phase != Phase::kFitting) return;
  {
    std::lock_guard<std::mutex> lock(s.job->mutex);
    if (!s.job->done) return;
  }
  s.worker.join();
  if (!s.job->model) {
    s.phase = Phase::kDrawing;
    s.message = s.job->error + "  |  r: restart";
    Say(s, "fit failed: " + s.job->error);
    return;
  }
  s.model = s.job->model;
  nlohmann::json provenance;
  provenance["input_kind"] = "sketch window";
  provenance["summary"] = nlohmann::json::parse(s.job->summary.ToJson());
  provenance["summary"].erase("log");
  s.model->provenance_json = provenance.dump();
  s.summary = s.job->summary;
  Scene scene = s.options->scene;
  // The stroke as repaired where it was drawn (pixels: the thresholds are relative to the drawing),
  // then checked again on the surface.
  scene.pixels = s.check->cleaned;
  for (const StrokeRepair& r : s.check->repairs) Say(s, "repaired: " + r.description);
  try {
    s.overlay =
        plot_internal::ToMat(RenderOverlay(*s.model, scene, plot_internal::FromMat(background)));
  } catch (const Error& e) {
    s.overlay.release();
    s.message = std::string("fitted, but the overlay failed: ") + e.what();
  }
  s.phase = Phase::kFitted;
  char buf[160];
  std::snprintf(buf, sizeof buf, "fit done: hausdorff %.6g (%.4f of bbox), %s", s.summary.hausdorff,
                s.summary.hausdorff_normalised, ToString(s.summary.termination));
  Say(s, buf);
}

void Save(WindowState& s) {
  if (s.sketch.cols() == 0 && !s.model) {
    s.message = "nothing to save yet: draw a loop and press Enter";
    return;
  }
  try {
    const std::filesystem::path dir(s.options->output_dir);
    std::filesystem::create_directories(dir);
    const std::string sketch_path = (dir / "sketch.csv").string();
    WriteSketchCsv(s.sketch, sketch_path);
    std::string saved = sketch_path;
    if (s.model) {
      const std::string model_path = (dir / "model.json").string();
      SaveModel(*s.model, model_path);
      saved += ", " + model_path;
      if (!s.overlay.empty()) {
        const std::string overlay_path = (dir / "overlay.png").string();
        WriteImage(plot_internal::FromMat(s.overlay), overlay_path);
        saved += ", " + overlay_path;
      }
    }
    s.message = "saved " + saved;
    Say(s, s.message);
  } catch (const std::exception& e) {
    s.message = std::string("cannot save: ") + e.what();
    Say(s, s.message);
  }
}

cv::Mat Frame(const WindowState& s, const cv::Mat& background) {
  cv::Mat canvas;
  if (s.phase == Phase::kFitted && !s.overlay.empty()) {
    canvas = s.overlay.clone();
  } else {
    canvas = background.clone();
    const int w = std::max(2, static_cast<int>(std::lround(2 / s.scale)));
    if (s.stroke.size() >= 2) {
      const bool ok = s.check && s.check->admissible && !s.pressed;
      const bool repaired = ok && !s.check->repairs.empty();
      // A repaired stroke: what was drawn in grey under the curve that will be fitted.
      plot_internal::DrawPixelPath(canvas, StrokeMatrix(s.stroke), false,
                                   repaired ? cv::Scalar(150, 150, 150)
                                   : ok     ? cv::Scalar(40, 160, 40)
                                            : cv::Scalar(0, 140, 255),
                                   repaired ? std::max(1, w - 1) : w);
      if (repaired)
        plot_internal::DrawPixelPath(canvas, s.check->cleaned, true, cv::Scalar(40, 160, 40), w);
    }
    if (s.check && !s.pressed && s.stroke.size() >= 2) {
      // The gap between the last and the first point: grey when it is closed automatically.
      const cv::Scalar gap = s.check->closed ? cv::Scalar(130, 130, 130) : cv::Scalar(30, 30, 220);
      cv::line(canvas, s.stroke.back(), s.stroke.front(), gap, std::max(1, w - 1), cv::LINE_AA);
      for (const Crossing& c : s.check->crossings)
        cv::circle(canvas, cv::Point2d(c.point.x(), c.point.y()), 4 * w, cv::Scalar(30, 30, 220), w,
                   cv::LINE_AA);
      // Each repair where it was made, named.
      for (const StrokeRepair& r : s.check->repairs) {
        const cv::Point2d at(r.point.x(), r.point.y());
        cv::circle(canvas, at, 5 * w, cv::Scalar(220, 120, 30), w, cv::LINE_AA);
        cv::putText(canvas, ToString(r.kind), at + cv::Point2d(6.0 * w, -4.0 * w),
                    plot_internal::kFontFace(), 0.4 * w, cv::Scalar(220, 120, 30), 1, cv::LINE_AA);
      }
    }
  }
  cv::Mat shown;
  if (s.scale != 1.0) {
    cv::resize(canvas, shown, cv::Size(), s.scale, s.scale, cv::INTER_AREA);
  } else {
    shown = canvas;
  }
  // Status strip below the image (not part of the image, so mouse rows there are ignored).
  const int strip = 44;
  cv::Mat frame(shown.rows + strip, shown.cols, CV_8UC3, cv::Scalar(50, 50, 50));
  shown.copyTo(frame(cv::Rect(0, 0, shown.cols, shown.rows)));
  const double font = 0.45;
  cv::putText(frame, StatusLine(s), {8, shown.rows + 17}, plot_internal::kFontFace(), font,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  cv::putText(frame, "drag: draw   Enter: project + fit   s: save   r: restart   Esc: stop fit / quit",
              {8, shown.rows + 37}, plot_internal::kFontFace(), font, cv::Scalar(190, 190, 190), 1,
              cv::LINE_AA);
  return frame;
}

}  // namespace

int RunSketchWindow(const SketchWindowOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("sketch window: " + why);
  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((display == nullptr || *display == 0) && (wayland == nullptr || *wayland == 0))
    throw Error("sketch window: no display (DISPLAY is not set); run it under xvfb-run for tests");

  const PinholeCamera& camera = options.scene.camera;
  const cv::Mat background =
      options.image ? plot_internal::ToMat(*options.image)
                    : cv::Mat(camera.height, camera.width, CV_8UC3, cv::Scalar(225, 225, 225));
  WindowState s;
  s.options = &options;
  s.scale = std::min({1.0, static_cast<double>(options.max_display_width) / camera.width,
                      static_cast<double>(options.max_display_height) / camera.height});
  s.sketch.resize(2, 0);
  try {
    cv::namedWindow(options.window_name, cv::WINDOW_AUTOSIZE | cv::WINDOW_GUI_NORMAL);
  } catch (const cv::Exception& e) {
    throw Error(std::string("sketch window: cannot open a window: ") + e.what());
  }
  cv::setMouseCallback(options.window_name, OnMouse, &s);
  Say(s,
      "window open (" + std::to_string(camera.width) + "x" + std::to_string(camera.height) + ")");
  bool quit = false, shown_once = false;
  while (!quit) {
    UpdateCheck(s);
    PollFit(s, background);
    cv::imshow(options.window_name, Frame(s, background));
    const int raw = cv::waitKeyEx(30);
    if (shown_once && cv::getWindowProperty(options.window_name, cv::WND_PROP_VISIBLE) < 1) break;
    shown_once = true;
    if (raw < 0) continue;
    const int key = raw & 0xFFFF;
    if (key == 27 || raw == 0x01000000) {
      if (s.phase == Phase::kFitting) {
        // Esc while fitting stops the fit (the best model so far is shown); Esc again quits.
        std::lock_guard<std::mutex> lock(s.job->mutex);
        s.job->stop = true;
        s.message = "stopping the fit...";
      } else {
        quit = true;
      }
    } else if (key == 13 || key == 10 || raw == 0x01000004 || raw == 0x01000005 || key == 0xFF0D ||
               key == 0xFF8D) {
      if (s.phase == Phase::kDrawing && !s.pressed) {
        s.last_check = Clock::time_point{};
        s.dirty = true;
        UpdateCheck(s);
        StartFit(s);
        if (!s.message.empty()) Say(s, s.message);
      }
    } else if (key == 's' || key == 'S') {
      if (s.phase != Phase::kFitting) Save(s);
    } else if (key == 'r' || key == 'R') {
      if (s.phase != Phase::kFitting) {
        s.Restart();
        Say(s, "restart");
      }
    }
  }
  if (s.phase == Phase::kFitting) {
    {
      std::lock_guard<std::mutex> lock(s.job->mutex);
      s.job->stop = true;
    }
    s.message = "waiting for the fit to stop...";
    cv::imshow(options.window_name, Frame(s, background));
    cv::waitKey(1);
  }
  if (s.worker.joinable()) s.worker.join();
  cv::destroyWindow(options.window_name);
  Say(s, "bye");
  return 0;
}

}  // namespace sddt
