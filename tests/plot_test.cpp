// Figures, overlay and image IO: every plot kind renders at the requested size for a base model,
// a perturbed model and a (briefly) fitted model, and each legend colour appears where the
// geometry says; the overlay puts the learned cycle where cv::projectPoints does.
#include "sddt/plot.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "sddt/admissibility.hpp"
#include "sddt/base_system.hpp"
#include "sddt/error.hpp"
#include "sddt/evaluation.hpp"
#include "sddt/fit.hpp"
#include "sddt/policy.hpp"
#include "sddt/sketch.hpp"
#include "testing/cli.hpp"
#include "testing/shapes.hpp"

namespace sddt {
namespace {

namespace fs = std::filesystem;
using Pixel = std::function<bool(const Eigen::Vector3i&)>;

bool IsRed(const Eigen::Vector3i& c) { return c[0] - std::max(c[1], c[2]) > 80; }
bool IsGreen(const Eigen::Vector3i& c) { return c[1] - std::max(c[0], c[2]) > 60; }
bool IsBlue(const Eigen::Vector3i& c) { return c[2] - std::max(c[0], c[1]) > 80; }
bool IsBlack(const Eigen::Vector3i& c) { return c.maxCoeff() < 90; }
bool IsGrey(const Eigen::Vector3i& c) { return c.maxCoeff() - c.minCoeff() < 30 && c[0] < 235; }

// Is there a pixel of the colour within `radius` pixels of `at`?
bool ColourNear(const Image& image, const Eigen::Vector2d& at, const Pixel& is, int radius = 3) {
  const int cx = static_cast<int>(std::lround(at.x())), cy = static_cast<int>(std::lround(at.y()));
  for (int y = cy - radius; y <= cy + radius; ++y)
    for (int x = cx - radius; x <= cx + radius; ++x)
      if (x >= 0 && y >= 0 && x < image.width && y < image.height && is(image.Rgb(x, y)))
        return true;
  return false;
}

double NonWhiteFraction(const Image& image) {
  int count = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      if (image.Rgb(x, y).minCoeff() < 240) ++count;
  return static_cast<double>(count) / (image.width * image.height);
}

// Distance in pixels from q to the nearest of the points (in sketch units) drawn in the panel.
double PixelDistance(const PlotPanel& panel, const Eigen::Vector2d& q_px,
                     const Eigen::Matrix2Xd& points) {
  double best = INFINITY;
  for (int k = 0; k < points.cols(); ++k)
    best = std::min(best, (panel.SketchToPixel(points.col(k)) - q_px).norm());
  return best;
}

InnArchitecture SmallArchitecture() {
  InnArchitecture a;
  a.blocks = 3;
  a.width = 8;
  a.depth = 1;
  return a;
}

// An identity model around the ellipse's centre, with the INN's outputs drawn at scale 0.2 so
// the learned cycle differs visibly from the base circle.
Model PerturbedModel() {
  Model model = Model::Identity(2.0, Eigen::Vector2d(10, 5), SmallArchitecture());
  CouplingInn inn(model.architecture);
  inn.Initialise(7, 0.2);
  model.parameters = inn.parameters();
  return model;
}

Eigen::Matrix2Xd TargetEllipse() {
  return testing::Ellipse(3.0, 1.5, 200, 0.0, Eigen::Vector2d(10, 5));
}

PlotOptions Options(PlotKind kind, int width = 420, int height = 380) {
  PlotOptions o;
  o.kind = kind;
  o.width = width;
  o.height = height;
  o.cycle_samples = 240;
  o.trajectory_starts = 3;
  o.trajectory_periods = 1.5;
  return o;
}

const std::vector<PlotKind> kKinds = {PlotKind::kCycles,       PlotKind::kField,
                                      PlotKind::kTransport,    PlotKind::kCircles,
                                      PlotKind::kTrajectories, PlotKind::kAll};

TEST(PlotKind, NamesRoundTrip) {
  for (PlotKind k : kKinds) EXPECT_EQ(PlotKindFromString(ToString(k)), k);
  EXPECT_THROW(PlotKindFromString("pie"), InputError);
}

TEST(PlotOptions, RejectsBadValues) {
  PlotOptions o;
  EXPECT_TRUE(o.IsValid(nullptr));
  o.width = 10;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("width"), std::string::npos);
  EXPECT_THROW(RenderPlot(Model::Identity(1.0), Eigen::Matrix2Xd(2, 0), o), InputError);
  o = PlotOptions();
  o.circle_radii = {0.5, -1};
  EXPECT_FALSE(o.IsValid(nullptr));
}

// Every kind, for the base model and a perturbed one, with and without a sketch.
TEST(RenderPlot, EveryKindHasTheRequestedSizeAndIsNotBlank) {
  const std::vector<Model> models = {Model::Identity(2.0, Eigen::Vector2d(10, 5)),
                                     PerturbedModel()};
  for (const Model& model : models) {
    for (PlotKind kind : kKinds) {
      for (bool with_sketch : {true, false}) {
        const int w = kind == PlotKind::kAll ? 900 : 420, h = kind == PlotKind::kAll ? 600 : 380;
        const Plot plot = RenderPlot(model, with_sketch ? TargetEllipse() : Eigen::Matrix2Xd(2, 0),
                                     Options(kind, w, h));
        SCOPED_TRACE(std::string(ToString(kind)) + (with_sketch ? " with sketch" : ""));
        EXPECT_EQ(plot.image.width, w);
        EXPECT_EQ(plot.image.height, h);
        ASSERT_EQ(plot.image.bgr.size(), static_cast<std::size_t>(w) * h * 3);
        const double ink = NonWhiteFraction(plot.image);
        EXPECT_GT(ink, 0.01);
        EXPECT_LT(ink, 0.9);
        const std::size_t panels = kind == PlotKind::kAll            ? 8
                                   : kind == PlotKind::kTrajectories ? 4
                                                                     : 1;
        EXPECT_EQ(plot.panels.size(), panels);
      }
    }
  }
}

TEST(RenderPlot, CyclesShowsEachCurveInItsColourWhereItLies) {
  const Model model = PerturbedModel();
  const Eigen::Matrix2Xd sketch = TargetEllipse();
  const Plot plot = RenderPlot(model, sketch, Options(PlotKind::kCycles, 600, 500));
  ASSERT_EQ(plot.panels.size(), 1u);
  const PlotPanel& panel = plot.panels[0];
  const Policy policy(model);
  const Eigen::Matrix2Xd learned = policy.LimitCycle(60);
  const Eigen::Matrix2Xd base =
      FromNormalised(model.normalisation, BaseSystem(model.base).SampleCycle(60));
  int red_checked = 0;
  for (int k = 0; k < learned.cols(); ++k) {
    const Eigen::Vector2d px = panel.SketchToPixel(learned.col(k));
    if (panel.InLegend(px)) continue;  // washed out under the legend box
    EXPECT_TRUE(ColourNear(plot.image, px, IsRed)) << k;
    ++red_checked;
  }
  EXPECT_GT(red_checked, 40);
  // Green and blue where no other curve (or the legend) is drawn on top.
  int green_checked = 0, blue_checked = 0;
  const Eigen::Matrix2Xd dense_learned = policy.LimitCycle(2000);
  for (int k = 0; k < sketch.cols(); k += 5) {
    const Eigen::Vector2d px = panel.SketchToPixel(sketch.col(k));
    if (PixelDistance(panel, px, dense_learned) < 8) continue;
    if (panel.InLegend(px)) continue;
    EXPECT_TRUE(ColourNear(plot.image, px, IsGreen)) << "sketch point " << k;
    ++green_checked;
  }
  for (int k = 0; k < base.cols(); ++k) {
    const Eigen::Vector2d px = panel.SketchToPixel(base.col(k));
    if (PixelDistance(panel, px, dense_learned) < 8 || PixelDistance(panel, px, sketch) < 8)
      continue;
    if (panel.InLegend(px)) continue;
    EXPECT_TRUE(ColourNear(plot.image, px, IsBlue)) << "base point " << k;
    ++blue_checked;
  }
  EXPECT_GT(green_checked, 5);
  EXPECT_GT(blue_checked, 3);
  // The Hausdorff witnesses are marked in black.
  const CycleEvaluation e = EvaluateCycle(model, sketch);
  EXPECT_TRUE(ColourNear(plot.image, panel.SketchToPixel(e.witness_sketch), IsBlack, 6));
  EXPECT_TRUE(ColourNear(plot.image, panel.SketchToPixel(e.witness_cycle), IsBlack, 6));
}

TEST(RenderPlot, PlaneIsDrawnWithARightAndBUp) {
  const Plot plot =
      RenderPlot(PerturbedModel(), TargetEllipse(), Options(PlotKind::kCycles, 500, 500));
  const PlotPanel& p = plot.panels[0];
  const Eigen::Vector2d o = p.SketchToPixel({0, 0});
  EXPECT_GT(p.SketchToPixel({1, 0}).x(), o.x());
  EXPECT_LT(p.SketchToPixel({0, 1}).y(), o.y());  // rows grow downwards
  // Equal aspect: one unit is as many pixels along a as along b.
  EXPECT_NEAR((p.SketchToPixel({1, 0}) - o).norm(), (p.SketchToPixel({0, 1}) - o).norm(), 1e-9);
  // The drawn geometry lies inside the plot area.
  const Eigen::Matrix2Xd learned = Policy(PerturbedModel()).LimitCycle(100);
  for (int k = 0; k < learned.cols(); ++k) {
    const Eigen::Vector2d px = p.SketchToPixel(learned.col(k));
    EXPECT_GT(px.x(), p.rect[0]);
    EXPECT_LT(px.x(), p.rect[0] + p.rect[2]);
    EXPECT_GT(px.y(), p.rect[1]);
    EXPECT_LT(px.y(), p.rect[1] + p.rect[3]);
  }
}

TEST(RenderPlot, FieldDrawsTheLimitCycleInBlack) {
  const Model model = PerturbedModel();
  const Plot plot = RenderPlot(model, TargetEllipse(), Options(PlotKind::kField, 600, 600));
  const Eigen::Matrix2Xd learned = Policy(model).LimitCycle(50);
  for (int k = 0; k < learned.cols(); ++k)
    EXPECT_TRUE(ColourNear(plot.image, plot.panels[0].SketchToPixel(learned.col(k)), IsBlack, 2))
        << k;
}

TEST(RenderPlot, TransportJoinsBasePointsToTheirImages) {
  const Model model = PerturbedModel();
  PlotOptions o = Options(PlotKind::kTransport, 600, 600);
  o.transport_lines = 12;
  const Plot plot = RenderPlot(model, Eigen::Matrix2Xd(2, 0), o);
  const PlotPanel& panel = plot.panels[0];
  const Eigen::Matrix2Xd y = BaseSystem(model.base).SampleCycle(o.transport_lines);
  const Eigen::Matrix2Xd from = FromNormalised(model.normalisation, y);
  const Eigen::Matrix2Xd to = FromNormalised(model.normalisation, Policy(model).inn().Forward(y));
  int grey = 0, checked = 0;
  for (int k = 0; k < y.cols(); ++k) {
    EXPECT_TRUE(ColourNear(plot.image, panel.SketchToPixel(from.col(k)), IsBlue)) << k;
    EXPECT_TRUE(ColourNear(plot.image, panel.SketchToPixel(to.col(k)), IsRed)) << k;
    const Eigen::Vector2d a = panel.SketchToPixel(from.col(k)), b = panel.SketchToPixel(to.col(k));
    if ((a - b).norm() < 20) continue;
    ++checked;
    grey += ColourNear(plot.image, 0.5 * (a + b), IsGrey, 1);
  }
  ASSERT_GT(checked, 3);
  EXPECT_GE(grey, checked - 1);  // a line may pass under another curve
}

TEST(RenderPlot, CirclesPushesEachRadiusThroughF) {
  const Model model = PerturbedModel();
  PlotOptions o = Options(PlotKind::kCircles, 600, 600);
  o.circle_radii = {0.5, 1.0, 1.5};
  const Plot plot = RenderPlot(model, TargetEllipse(), o);
  const PlotPanel& panel = plot.panels[0];
  const Policy policy(model);
  const Eigen::Matrix2Xd learned = policy.LimitCycle(40);
  for (int k = 0; k < learned.cols(); ++k)
    EXPECT_TRUE(ColourNear(plot.image, panel.SketchToPixel(learned.col(k)), IsRed)) << k;
  // The image of the circle of radius 0.5 R is drawn (non-white) at F of its points.
  Eigen::Matrix2Xd c(2, 24);
  for (int k = 0; k < c.cols(); ++k) {
    const double phi = 2 * M_PI * k / c.cols();
    c.col(k) =
        model.base.centre + 0.5 * model.base.radius * Eigen::Vector2d(std::cos(phi), std::sin(phi));
  }
  const Eigen::Matrix2Xd image = FromNormalised(model.normalisation, policy.inn().Forward(c));
  const Pixel ink = [](const Eigen::Vector3i& rgb) { return rgb.minCoeff() < 225; };
  for (int k = 0; k < image.cols(); ++k)
    EXPECT_TRUE(ColourNear(plot.image, panel.SketchToPixel(image.col(k)), ink, 2)) << k;
}

TEST(RenderPlot, TrajectoriesHasFourViewsWithTheCycleInEach) {
  const Model model = PerturbedModel();
  const Plot plot =
      RenderPlot(model, Eigen::Matrix2Xd(2, 0), Options(PlotKind::kTrajectories, 700, 700));
  ASSERT_EQ(plot.panels.size(), 4u);
  const Eigen::Matrix2Xd learned = Policy(model).LimitCycle(30);
  // Front view: the cycle itself. Every view: its projection of the cycle (at y = 0).
  for (const PlotPanel& panel : plot.panels) {
    int red = 0;
    for (int k = 0; k < learned.cols(); ++k)
      red += ColourNear(plot.image, panel.SketchToPixel(learned.col(k)), IsRed, 2);
    EXPECT_GE(red, learned.cols() - 3) << panel.title;  // a rollout may cross on top
  }
}

TEST(RenderPlot, AllIsAContactSheetOfEveryPanel) {
  const Plot plot =
      RenderPlot(PerturbedModel(), TargetEllipse(), Options(PlotKind::kAll, 1200, 800));
  ASSERT_EQ(plot.panels.size(), 8u);
  // Panels do not overlap and lie inside the sheet.
  for (std::size_t i = 0; i < plot.panels.size(); ++i) {
    const Eigen::Vector4i r = plot.panels[i].rect;
    EXPECT_GE(r[0], 0);
    EXPECT_GE(r[1], 0);
    EXPECT_LE(r[0] + r[2], 1200);
    EXPECT_LE(r[1] + r[3], 800);
    for (std::size_t j = 0; j < i; ++j) {
      const Eigen::Vector4i q = plot.panels[j].rect;
      const bool apart =
          r[0] + r[2] <= q[0] || q[0] + q[2] <= r[0] || r[1] + r[3] <= q[1] || q[1] + q[3] <= r[1];
      EXPECT_TRUE(apart) << i << " overlaps " << j;
    }
  }
}

// A short fit with a tiny network: the figures of a model that came out of Fit().
TEST(RenderPlot, EveryKindRendersForAFittedModel) {
  FitOptions fit;
  fit.architecture = SmallArchitecture();
  fit.sketch_samples = 64;
  fit.cycle_samples = 64;
  fit.max_iterations = 30;
  fit.max_time_in_seconds = 600;  // bounded by iterations, not by this machine's speed
  FitSummary summary;
  const Eigen::Matrix2Xd sketch = testing::RoundedSquare(1.0, 0.4, 120);
  const Model model = Fit(SurfaceSketch::Prepare(sketch), fit, &summary);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.FullReport();
  for (PlotKind kind : kKinds) {
    const int w = kind == PlotKind::kAll ? 900 : 400, h = kind == PlotKind::kAll ? 600 : 400;
    const Plot plot = RenderPlot(model, sketch, Options(kind, w, h));
    EXPECT_EQ(plot.image.width, w);
    EXPECT_EQ(plot.image.height, h);
    EXPECT_GT(NonWhiteFraction(plot.image), 0.01) << ToString(kind);
  }
  // The fitted cycle hugs the square: green or red along the sketch.
  const Plot plot = RenderPlot(model, sketch, Options(PlotKind::kCycles, 500, 500));
  const Pixel red_or_green = [](const Eigen::Vector3i& c) { return IsRed(c) || IsGreen(c); };
  const PlotPanel& panel = plot.panels[0];
  EXPECT_GT(panel.legend[2], 0);
  for (int k = 0; k < sketch.cols(); k += 10) {
    const Eigen::Vector2d px = panel.SketchToPixel(sketch.col(k));
    if (panel.InLegend(px)) continue;
    EXPECT_TRUE(ColourNear(plot.image, px, red_or_green)) << k;
  }
}

// ---------------------------------------------------------------------------------------------

struct OverlayFixture : ::testing::Test {
  Scene scene;
  Model model;
  void SetUp() override {
    scene.camera.width = 640;
    scene.camera.height = 480;
    scene.camera.K << 500, 0, 330, 0, 510, 235, 0, 0, 1;
    scene.camera.dist << -0.15, 0.03, 0.001, -0.002, 0.0;
    // Camera a little off-axis and turned, looking at the plane z = 2 (world).
    scene.camera.X_WC = Eigen::Translation3d(0.1, -0.05, 0.0) *
                        Eigen::AngleAxisd(0.12, Eigen::Vector3d::UnitY()) *
                        Eigen::AngleAxisd(-0.05, Eigen::Vector3d::UnitX());
    scene.plane = Plane{Eigen::Vector3d(0, 0, 2), Eigen::Vector3d(0, 0, 1)};
    // Surface frame: x_S = x_W, y_S = z_W (away from the camera), z_S = x_S x y_S = -y_W (up).
    Eigen::Matrix3d R;
    R << 1, 0, 0, 0, 0, -1, 0, 1, 0;
    model = Model::Identity(0.4, Eigen::Vector2d(0.05, -0.02), SmallArchitecture());
    CouplingInn inn(model.architecture);
    inn.Initialise(3, 0.2);
    model.parameters = inn.parameters();
    model.X_WS = Eigen::Isometry3d::Identity();
    model.X_WS.linear() = R;
    model.X_WS.translation() = Eigen::Vector3d(0, 0, 2);
  }

  // cv::projectPoints, independently of the library's projection helper.
  Eigen::Vector2d CvProject(const Eigen::Vector3d& p_W) const {
    const Eigen::Isometry3d X_CW = scene.camera.X_WC.inverse();
    cv::Mat R, rvec, K, dist;
    const Eigen::Matrix3d R_CW = X_CW.linear();
    cv::eigen2cv(R_CW, R);
    cv::Rodrigues(R, rvec);
    const cv::Mat tvec = (cv::Mat_<double>(3, 1) << X_CW.translation().x(), X_CW.translation().y(),
                          X_CW.translation().z());
    cv::eigen2cv(scene.camera.K, K);
    cv::eigen2cv(Eigen::Matrix<double, 5, 1>(scene.camera.dist), dist);
    std::vector<cv::Point3d> in{{p_W.x(), p_W.y(), p_W.z()}};
    std::vector<cv::Point2d> out;
    cv::projectPoints(in, rvec, tvec, K, dist, out);
    return Eigen::Vector2d(out[0].x, out[0].y);
  }
};

TEST_F(OverlayFixture, CycleIsDrawnWhereProjectPointsPutsIt) {
  const Image image = RenderOverlay(model, scene, std::nullopt);
  EXPECT_EQ(image.width, 640);
  EXPECT_EQ(image.height, 480);
  const Eigen::Matrix2Xd cycle = Policy(model).LimitCycle(36);
  int checked = 0;
  for (int k = 0; k < cycle.cols(); ++k) {
    const Eigen::Vector3d p_W = model.X_WS * Eigen::Vector3d(cycle(0, k), 0, cycle(1, k));
    const Eigen::Vector2d expected = CvProject(p_W);
    // The library's projection helper agrees with OpenCV to round-off.
    EXPECT_LT((ProjectToImage(scene.camera, p_W) - expected).norm(), 1e-9);
    if (expected.x() < 150 && expected.y() < 90) continue;  // under the legend
    EXPECT_TRUE(ColourNear(image, expected, IsRed, 2)) << k << ": " << expected.transpose();
    ++checked;
  }
  EXPECT_GT(checked, 30);
}

TEST_F(OverlayFixture, DrawsTheSketchPixelsOnTheBackground) {
  scene.pixels = Eigen::Matrix2Xd(2, 40);
  for (int k = 0; k < 40; ++k) {
    const double phi = 2 * M_PI * k / 40;
    scene.pixels.col(k) << 320 + 200 * std::cos(phi), 240 + 180 * std::sin(phi);
  }
  Image background(640, 480, 0);
  for (std::size_t i = 0; i < background.bgr.size(); i += 3) background.bgr[i] = 90;  // blue-ish
  const Image image = RenderOverlay(model, scene, background);
  for (int k = 0; k < 40; ++k) EXPECT_TRUE(ColourNear(image, scene.pixels.col(k), IsGreen, 2)) << k;
  // Far from everything the background is untouched.
  EXPECT_EQ(image.Rgb(635, 475), Eigen::Vector3i(0, 0, 90));
  EXPECT_THROW(RenderOverlay(model, scene, Image(100, 100)), InputError);
}

TEST_F(OverlayFixture, PointsBehindTheCameraAreLeftOut) {
  // Turn the surface so that half of the cycle lies behind the camera: no throw, an image.
  model.X_WS.translation() = Eigen::Vector3d(0, 0, 0.05);
  model.X_WS.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                        model.X_WS.linear();
  const Image image = RenderOverlay(model, scene, std::nullopt);
  EXPECT_EQ(image.width, 640);
}

// ---------------------------------------------------------------------------------------------

struct PlotFiles : testing::CliTest {
  // The exit status; Err() gives the last run's stderr.
  int Run(const std::string& args, const std::string& env = "") {
    last_ = CliTest::Run(args, env);
    return last_.code;
  }
  std::string Err() const { return last_.err; }
  testing::CliResult last_;
};

TEST_F(PlotFiles, PngRoundTripIsExact) {
  const Plot plot = RenderPlot(PerturbedModel(), TargetEllipse(), Options(PlotKind::kCycles));
  WriteImage(plot.image, Path("a.png"));
  const Image back = ReadImage(Path("a.png"));
  EXPECT_EQ(back.width, plot.image.width);
  EXPECT_EQ(back.height, plot.image.height);
  EXPECT_EQ(back.bgr, plot.image.bgr);
  EXPECT_THROW(ReadImage(Path("missing.png")), InputError);
  EXPECT_THROW(WriteImage(plot.image, Path("no/such/dir/a.png")), InputError);
  // The extension is the file name's: a dot in a directory's name is not one (PNG by default).
  std::filesystem::create_directories(Path("figures.d"));
  WriteImage(plot.image, Path("figures.d/cycle"));
  EXPECT_EQ(ReadImage(Path("figures.d/cycle")).bgr, plot.image.bgr);
}

// A sheet larger than an image sddt reads back is refused before anything is drawn or written.
TEST_F(PlotFiles, GalleryRefusesASheetOfTooManyPixels) {
  SaveModel(PerturbedModel(), Path("m.json"));
  WriteSketchCsv(TargetEllipse(), Path("s.csv"));
  std::string pairs;
  for (int i = 0; i < 17; ++i) pairs += " " + Path("m.json") + " " + Path("s.csv");
  // 17 tiles of 4000 px in one row: 68000 x 4000 = 2.72e8 pixels, above 2^28.
  EXPECT_EQ(Run("gallery" + pairs + " --columns 17 --tile 4000 -o " + Path("g.png")), 2);
  EXPECT_NE(Err().find("more than 268435456 pixels"), std::string::npos) << Err();
  EXPECT_FALSE(std::filesystem::exists(Path("g.png")));
}

// The gallery tiles each pair's cycles figure in reading order: tile i is, pixel for pixel, the
// legend-free cycles plot of pair i titled by the model's name.
TEST_F(PlotFiles, GalleryTilesTheCyclesFigures) {
  SaveModel(PerturbedModel(), Path("wobbly.model.json"));
  SaveModel(Model::Identity(1.0, Eigen::Vector2d::Zero(), PerturbedModel().architecture),
            Path("round.model.json"));
  WriteSketchCsv(TargetEllipse(), Path("sketch.csv"));
  ASSERT_EQ(Run("gallery " + Path("wobbly.model.json") + " " + Path("sketch.csv") + " " +
                Path("round.model.json") + " " + Path("sketch.csv") + " " +
                Path("wobbly.model.json") + " " + Path("sketch.csv") +
                " --columns 2 --tile 240 -o " + Path("g.png")),
            0)
      << Err();
  const Image g = ReadImage(Path("g.png"));
  ASSERT_EQ(g.width, 480);
  ASSERT_EQ(g.height, 480);
  PlotOptions options;
  options.width = options.height = 240;
  options.legend = false;
  options.title = "round";
  // The sketch as the gallery sees it: read back from the file and cleaned like fit and eval do.
  const Eigen::Matrix2Xd sketch = CheckAdmissibility(ReadSketch(Path("sketch.csv")).points).cleaned;
  const Plot second = RenderPlot(LoadModel(Path("round.model.json")), sketch, options);
  int differing = 0;
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 240; ++x) differing += (g.Rgb(240 + x, y) != second.image.Rgb(x, y));
  }
  EXPECT_EQ(differing, 0);
  // The fourth tile is empty (white).
  EXPECT_EQ(g.Rgb(240 + 120, 240 + 120), Eigen::Vector3i(255, 255, 255));
  EXPECT_EQ(Run("gallery " + Path("round.model.json") + " -o " + Path("x.png")), 2);
  EXPECT_NE(Err().find("pairs"), std::string::npos) << Err();
  EXPECT_EQ(Run("gallery " + Path("missing.json") + " " + Path("sketch.csv") + " -o " +
                Path("x.png")),
            1);
  EXPECT_FALSE(fs::exists(Path("x.png")));
}

TEST_F(PlotFiles, CliPlotOverlayAndSketchErrors) {
  SaveModel(PerturbedModel(), Path("model.json"));
  WriteSketchCsv(TargetEllipse(), Path("sketch.csv"));
  ASSERT_EQ(Run("plot " + Path("model.json") + " --sketch " + Path("sketch.csv") +
                " --kind transport --width 300 --height 250 -o " + Path("t.png")),
            0)
      << Err();
  const Image t = ReadImage(Path("t.png"));
  EXPECT_EQ(t.width, 300);
  EXPECT_EQ(t.height, 250);
  EXPECT_EQ(Run("plot " + Path("model.json") + " --kind pie -o " + Path("x.png")), 2);
  EXPECT_EQ(Run("plot " + Path("missing.json") + " -o " + Path("x.png")), 1);
  EXPECT_FALSE(fs::exists(Path("x.png")));

  // A scene without pixels for the overlay and the sketch window.
  std::ofstream(Path("scene.json"))
      << R"({"camera": {"width": 320, "height": 240, "K": [[300, 0, 160], [0, 300, 120], [0, 0, 1]],)"
      << R"( "dist": [0, 0, 0, 0, 0], "T_world_camera": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0],)"
      << R"( [0, 0, 0, 1]]}, "plane": {"point": [0, 0, 2], "normal": [0, 0, 1]},)"
      << R"( "pixels": [[100, 100], [200, 100], [200, 150], [100, 150]]})";
  Model model = PerturbedModel();
  model.X_WS.linear() << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  model.X_WS.translation() = Eigen::Vector3d(-10, 5, 30);  // the cycle around (0, 0, 30)
  SaveModel(model, Path("placed.json"));
  ASSERT_EQ(Run("overlay " + Path("placed.json") + " --scene " + Path("scene.json") + " -o " +
                Path("o.png")),
            0)
      << Err();
  const Image o = ReadImage(Path("o.png"));
  EXPECT_EQ(o.width, 320);
  EXPECT_EQ(o.height, 240);
  // Without a display the window refuses cleanly.
  EXPECT_EQ(Run("sketch --scene " + Path("scene.json") + " -o " + Path("win"),
                "env -u DISPLAY -u WAYLAND_DISPLAY"),
            1);
  EXPECT_NE(Err().find("DISPLAY"), std::string::npos) << Err();
}

}  // namespace
}  // namespace sddt
