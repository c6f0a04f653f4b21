// Ray-plane projector: synthetic scenes are imaged with OpenCV's own cv::projectPoints and
// recovered with every depth mode; the surface frame's orientation; every error names its pixel.
#include "sddt/projector.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include "testing/temp_dir.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "sddt/camera.hpp"
#include "sddt/constants.hpp"
#include "sddt/error.hpp"
#include "sddt/sketch.hpp"

namespace sddt {
namespace {


PinholeCamera TestCamera(bool distorted) {
  PinholeCamera camera;
  camera.width = 640;
  camera.height = 480;
  camera.K << 812.5, 0, 318.25, 0, 805.75, 243.5, 0, 0, 1;
  if (distorted) camera.dist << -0.21, 0.07, 0.0012, -0.0009, -0.012;
  return camera;
}

// Rotation whose columns are the camera axes in the world: z looks from `eye` at `target`.
Eigen::Matrix3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, double roll) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d helper =
      std::abs(z.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  Eigen::Vector3d x = helper.cross(z).normalized();
  Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d R;
  R << x, y, z;
  return R * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// OpenCV's forward model, world points -> pixels, through rvec/tvec as calibration code uses it.
Eigen::Matrix2Xd OpenCvProject(const PinholeCamera& camera, const Eigen::Matrix3Xd& p_W) {
  const Eigen::Isometry3d X_CW = camera.X_WC.inverse();
  cv::Mat R(3, 3, CV_64F), rvec, tvec(3, 1, CV_64F), K(3, 3, CV_64F), dist(5, 1, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      R.at<double>(r, c) = X_CW.linear()(r, c);
      K.at<double>(r, c) = camera.K(r, c);
    }
    tvec.at<double>(r) = X_CW.translation()(r);
  }
  for (int i = 0; i < 5; ++i) dist.at<double>(i) = camera.dist(i);
  cv::Rodrigues(R, rvec);
  std::vector<cv::Point3d> points;
  for (Eigen::Index i = 0; i < p_W.cols(); ++i)
    points.emplace_back(p_W(0, i), p_W(1, i), p_W(2, i));
  std::vector<cv::Point2d> pixels;
  cv::projectPoints(points, rvec, tvec, K, dist, pixels);
  Eigen::Matrix2Xd out(2, p_W.cols());
  for (Eigen::Index i = 0; i < p_W.cols(); ++i) out.col(i) << pixels[i].x, pixels[i].y;
  return out;
}

struct SyntheticScene {
  Scene scene;
  Eigen::Matrix3Xd p_W;  // ground truth
};

// A random oblique view of an ellipse drawn on a random plane; all pixels inside the image.
SyntheticScene MakeSynthetic(std::mt19937& rng, bool distorted) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int attempt = 0; attempt < 1000; ++attempt) {
    SyntheticScene s;
    Plane plane;
    plane.point = Eigen::Vector3d(unit(rng), unit(rng), unit(rng)) * 5.0;
    plane.normal = Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    if (plane.normal.norm() < 0.1) continue;
    plane.normal.normalize();
    // Viewing direction within ~65 degrees of the normal, from either side of the plane.
    Eigen::Vector3d offset = Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    offset -= offset.dot(plane.normal) * plane.normal;
    const double side = unit(rng) < 0 ? -1.0 : 1.0;
    const Eigen::Vector3d direction = (side * plane.normal + 1.6 * offset).normalized();
    const double distance = 2.0 + 3.0 * (unit(rng) + 1.0);
    PinholeCamera camera = TestCamera(distorted);
    camera.X_WC.translation() = plane.point + distance * direction;
    camera.X_WC.linear() = LookAt(camera.X_WC.translation(), plane.point, kPi * unit(rng));
    // Ellipse in the plane around the point, sized to the distance.
    const Eigen::Vector3d e1 = plane.normal.unitOrthogonal();
    const Eigen::Vector3d e2 = plane.normal.cross(e1);
    const int n = 40;
    s.p_W.resize(3, n);
    for (int i = 0; i < n; ++i) {
      const double t = 2 * kPi * i / n;
      s.p_W.col(i) = plane.point + 0.25 * distance * (std::cos(t) * e1 + 0.6 * std::sin(t) * e2);
    }
    s.scene.camera = camera;
    s.scene.plane = plane;
    s.scene.pixels = OpenCvProject(camera, s.p_W);
    bool inside = true;
    const Eigen::Isometry3d X_CW = camera.X_WC.inverse();
    Eigen::VectorXd z(n), r(n);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d p_C = X_CW * s.p_W.col(i);
      z(i) = p_C.z();
      r(i) = p_C.norm();
      inside = inside && p_C.z() > 0.5 && camera.Contains(s.scene.pixels.col(i));
      // Stay where the distortion polynomial is still monotonic.
      inside = inside && std::hypot(p_C.x() / p_C.z(), p_C.y() / p_C.z()) < 0.6;
    }
    if (!inside) continue;
    s.scene.depth_z = z;
    s.scene.range = r;
    return s;
  }
  ADD_FAILURE() << "no synthetic scene found";
  return {};
}

class ProjectorRecovery : public ::testing::TestWithParam<bool> {};

TEST_P(ProjectorRecovery, RecoversOpenCvProjectedPointsInEveryDepthMode) {
  const bool distorted = GetParam();
  std::mt19937 rng(distorted ? 7 : 3);
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const SyntheticScene s = MakeSynthetic(rng, distorted);
    const double scale = (s.p_W.colwise() - s.scene.camera.p_WO()).colwise().norm().maxCoeff();
    Eigen::Matrix2Xd plane_sketch;
    for (DepthMode mode : {DepthMode::kPlane, DepthMode::kZ, DepthMode::kRange}) {
      SCOPED_TRACE(DepthModeName(mode));
      const Projection p = ProjectPixels(s.scene, mode);
      EXPECT_LE((p.p_W - s.p_W).cwiseAbs().maxCoeff(), 1e-9 * scale);
      EXPECT_LE(p.max_distance_to_plane, 1e-9 * scale);
      // The sketch lies in the x,z-plane of S and maps back onto the 3D points.
      SurfaceFrame frame{p.X_WS};
      EXPECT_LE((frame.ToWorld(p.surface_points) - s.p_W).cwiseAbs().maxCoeff(), 1e-9 * scale);
      EXPECT_TRUE(p.X_WS.linear().isUnitary(1e-12));
      EXPECT_NEAR(p.X_WS.linear().determinant(), 1.0, 1e-12);
      if (mode == DepthMode::kPlane) {
        plane_sketch = p.surface_points;
      } else {
        EXPECT_LE((p.surface_points - plane_sketch).cwiseAbs().maxCoeff(), 1e-9 * scale);
      }
      // Fitting the plane instead of using the scene's gives the same sketch.
      if (mode != DepthMode::kPlane) {
        Scene without_plane = s.scene;
        without_plane.plane.reset();
        const Projection fitted = ProjectPixels(without_plane, mode);
        EXPECT_TRUE(fitted.plane_was_fitted);
        EXPECT_LE((fitted.surface_points - plane_sketch).cwiseAbs().maxCoeff(), 1e-9 * scale);
      }
    }
    // Our forward model is OpenCV's.
    EXPECT_LE((ProjectToImage(s.scene.camera, s.p_W) - s.scene.pixels).cwiseAbs().maxCoeff(), 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(Distortion, ProjectorRecovery, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& p) {
                           return p.param ? std::string("On") : std::string("Off");
                         });

TEST(Projector, UndistortionReprojectsToRoundOff) {
  const PinholeCamera camera = TestCamera(true);
  Eigen::Matrix2Xd pixels(2, 5);
  pixels << 0, 639, 320, 10, 600, 0, 479, 240, 400, 30;
  const Eigen::Matrix2Xd xy = UndistortPixels(camera, pixels);
  Eigen::Matrix3Xd p_C(3, 5);
  p_C.topRows<2>() = xy;
  p_C.row(2).setOnes();
  EXPECT_LE((ProjectToImage(camera, p_C) - pixels).cwiseAbs().maxCoeff(), 1e-10);
}

// A loop drawn counter-clockwise on the screen (v flipped to point up) must come out
// counter-clockwise (positive area) in (a, b), whatever the pose and the normal's sign.
TEST(Projector, CounterClockwiseOnScreenIsCounterClockwiseInTheSketch) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 30; ++trial) {
    SyntheticScene s = MakeSynthetic(rng, trial % 2 == 1);
    const PinholeCamera& camera = s.scene.camera;
    Eigen::Matrix2Xd pixels(2, 48);
    for (int i = 0; i < pixels.cols(); ++i) {
      const double t = 2 * kPi * i / pixels.cols();
      pixels.col(i) << camera.K(0, 2) + 60 * std::cos(t) + 20 * std::cos(2 * t),
          camera.K(1, 2) - 40 * std::sin(t);  // v down: minus sign makes it ccw on screen
    }
    s.scene.pixels = pixels;
    s.scene.depth_z.reset();
    s.scene.range.reset();
    for (double sign : {1.0, -1.0}) {
      s.scene.plane->normal *= sign;
      const Projection p = ProjectPixels(s.scene, DepthMode::kPlane);
      EXPECT_GT(SignedArea(p.surface_points), 0) << "trial " << trial;
      // y_S points away from the camera.
      EXPECT_GT(p.X_WS.linear().col(1).dot(p.X_WS.translation() - camera.p_WO()), 0);
    }
  }
}

TEST(Projector, FrontoParallelSketchIsTheImageScaledNotMirrored) {
  Scene scene;
  scene.camera = TestCamera(false);
  scene.plane = Plane{Eigen::Vector3d(0, 0, 5), Eigen::Vector3d(0, 0, -1)};
  scene.pixels.resize(2, 3);
  scene.pixels << 100, 500, 300, 100, 100, 400;  // top-left, top-right, bottom-middle
  const Projection p = ProjectPixels(scene, DepthMode::kPlane);
  // y_S = +z_C (away from the camera), x_S = image right, z_S = image up.
  EXPECT_TRUE(p.X_WS.linear().col(0).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  EXPECT_TRUE(p.X_WS.linear().col(1).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_TRUE(p.X_WS.linear().col(2).isApprox(-Eigen::Vector3d::UnitY(), 1e-12));
  const Eigen::Vector2d d01 = p.surface_points.col(1) - p.surface_points.col(0);
  const Eigen::Vector2d d02 = p.surface_points.col(2) - p.surface_points.col(0);
  EXPECT_NEAR(d01.x(), 400 * 5 / scene.camera.K(0, 0), 1e-12);
  EXPECT_NEAR(d01.y(), 0, 1e-12);
  EXPECT_NEAR(d02.x(), 200 * 5 / scene.camera.K(0, 0), 1e-12);
  EXPECT_NEAR(d02.y(), -300 * 5 / scene.camera.K(1, 1), 1e-12);  // lower on screen = lower b
  // The origin is the centroid of the points, so the sketch is centred.
  EXPECT_LE(p.surface_points.rowwise().mean().norm(), 1e-12);
}

// A wall to the camera's right (normal along x_C, seen edge-on in the image centre): the frame
// falls back to image up for z_S and is still not mirrored.
TEST(Projector, WallAlongTheViewingDirectionIsNotMirrored) {
  Scene scene;
  scene.camera = TestCamera(false);
  scene.plane = Plane{Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 0, 0)};
  scene.pixels.resize(2, 32);
  for (int i = 0; i < 32; ++i) {
    const double t = 2 * kPi * i / 32;
    scene.pixels.col(i) << 500 + 80 * std::cos(t), 240 - 60 * std::sin(t);  // ccw on screen
  }
  const Projection p = ProjectPixels(scene, DepthMode::kPlane);
  EXPECT_TRUE(p.X_WS.linear().col(1).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  EXPECT_TRUE(p.X_WS.linear().col(2).isApprox(-Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_NEAR(p.X_WS.linear().determinant(), 1.0, 1e-12);
  EXPECT_GT(SignedArea(p.surface_points), 0);
}

// --- errors ------------------------------------------------------------------------------------

std::string ErrorOf(const Scene& scene, DepthMode mode) {
  try {
    ProjectPixels(scene, mode);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

Scene FloorScene() {
  // Camera at the origin looking along +z; the plane y = 1 lies below it (y is down).
  Scene scene;
  scene.camera = TestCamera(false);
  scene.plane = Plane{Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 1, 0)};
  scene.pixels.resize(2, 4);
  scene.pixels << 300, 320, 340, 360, 300, 310, 320, 330;  // all below the horizon row 243.5
  return scene;
}

TEST(ProjectorErrors, EachNamesTheOffendingPixel) {
  {
    Scene scene = FloorScene();
    EXPECT_EQ(ErrorOf(scene, DepthMode::kPlane), "(no error)");
    scene.pixels(1, 2) = scene.camera.K(1, 2);  // on the horizon: parallel to the floor
    const std::string message = ErrorOf(scene, DepthMode::kPlane);
    EXPECT_NE(message.find("pixel 2"), std::string::npos) << message;
    EXPECT_NE(message.find("parallel"), std::string::npos) << message;
  }
  {
    Scene scene = FloorScene();
    scene.pixels(1, 1) = 100;  // above the horizon: the floor is behind the camera on this ray
    const std::string message = ErrorOf(scene, DepthMode::kPlane);
    EXPECT_NE(message.find("pixel 1"), std::string::npos) << message;
    EXPECT_NE(message.find("behind"), std::string::npos) << message;
  }
  {
    Scene scene = FloorScene();
    scene.pixels(0, 3) = 640;  // the image ends at 639.5
    const std::string message = ErrorOf(scene, DepthMode::kPlane);
    EXPECT_NE(message.find("pixel 3"), std::string::npos) << message;
    EXPECT_NE(message.find("outside"), std::string::npos) << message;
    scene.pixels(0, 3) = std::nan("");
    EXPECT_NE(ErrorOf(scene, DepthMode::kPlane).find("pixel 3"), std::string::npos);
  }
  {
    Scene scene = FloorScene();
    scene.depth_z = Eigen::VectorXd::Constant(4, 2.0);
    scene.range = Eigen::VectorXd::Constant(4, 2.0);
    EXPECT_EQ(ErrorOf(scene, DepthMode::kZ), "(no error)");
    (*scene.depth_z)(1) = 0.0;
    (*scene.range)(2) = -1.0;
    std::string message = ErrorOf(scene, DepthMode::kZ);
    EXPECT_NE(message.find("pixel 1"), std::string::npos) << message;
    EXPECT_NE(message.find("depth_z"), std::string::npos) << message;
    message = ErrorOf(scene, DepthMode::kRange);
    EXPECT_NE(message.find("pixel 2"), std::string::npos) << message;
    (*scene.range)(2) = std::numeric_limits<double>::infinity();
    message = ErrorOf(scene, DepthMode::kRange);
    EXPECT_NE(message.find("pixel 2"), std::string::npos) << message;
  }
  {
    Scene scene = FloorScene();
    scene.plane->point = scene.camera.p_WO();
    EXPECT_NE(ErrorOf(scene, DepthMode::kPlane).find("camera centre"), std::string::npos);
    scene.plane.reset();
    EXPECT_NE(ErrorOf(scene, DepthMode::kPlane).find("needs \"plane\""), std::string::npos);
    EXPECT_NE(ErrorOf(scene, DepthMode::kZ).find("needs \"depth_z\""), std::string::npos);
    EXPECT_NE(ErrorOf(scene, DepthMode::kRange).find("needs \"range\""), std::string::npos);
  }
  {
    // Without a plane the points must span one: pixels on a line give a clear error.
    Scene scene = FloorScene();
    scene.plane.reset();
    scene.pixels.row(1) = scene.pixels.row(0);
    scene.depth_z = Eigen::VectorXd::Constant(4, 3.0);
    EXPECT_NE(ErrorOf(scene, DepthMode::kZ).find("line"), std::string::npos);
  }
}

// --- scene files and the command line ------------------------------------------------------------

// A temporary directory named after this test file.
class TempDir : public testing::TempDir {
 public:
  TempDir() : testing::TempDir("sddt_projector_test") {}
};
using testing::WriteText;

nlohmann::json SceneJson(const SyntheticScene& s) {
  nlohmann::json j;
  j["camera"] = nlohmann::json::parse(CameraToJson(s.scene.camera));
  j["plane"] = {
      {"point", {s.scene.plane->point.x(), s.scene.plane->point.y(), s.scene.plane->point.z()}},
      {"normal",
       {s.scene.plane->normal.x(), s.scene.plane->normal.y(), s.scene.plane->normal.z()}}};
  j["pixels"] = nlohmann::json::array();
  for (Eigen::Index i = 0; i < s.scene.pixels.cols(); ++i) {
    j["pixels"].push_back({s.scene.pixels(0, i), s.scene.pixels(1, i)});
  }
  j["depth_z"] = std::vector<double>(s.scene.depth_z->data(),
                                     s.scene.depth_z->data() + s.scene.depth_z->size());
  j["range"] =
      std::vector<double>(s.scene.range->data(), s.scene.range->data() + s.scene.range->size());
  return j;
}

std::string ReadError(const std::string& text) {
  try {
    ReadSceneText(text, "scene.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SceneReader, RoundTripsAndNamesBadFields) {
  std::mt19937 rng(5);
  const SyntheticScene s = MakeSynthetic(rng, true);
  nlohmann::json j = SceneJson(s);
  const Scene read = ReadSceneText(j.dump(), "scene.json");
  EXPECT_EQ(read.pixels, s.scene.pixels);
  EXPECT_EQ(read.camera.K, s.scene.camera.K);
  EXPECT_EQ(read.camera.dist, s.scene.camera.dist);
  EXPECT_LE((read.camera.X_WC.matrix() - s.scene.camera.X_WC.matrix()).cwiseAbs().maxCoeff(),
            1e-15);
  EXPECT_EQ(*read.depth_z, *s.scene.depth_z);

  auto with = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json copy = j;
    edit(copy);
    return ReadError(copy.dump());
  };
  EXPECT_EQ(with([](nlohmann::json& c) {
              c["camera"]["K"] = {1, 2, 3};
            }),
            "scene.json: camera.K: expected a 3x3 array of numbers");
  EXPECT_EQ(with([](nlohmann::json& c) { c["camera"]["K"][1][2] = "x"; }),
            "scene.json: camera.K: expected a 3x3 array of numbers");
  EXPECT_EQ(with([](nlohmann::json& c) { c["camera"].erase("width"); }),
            "scene.json: camera.width: missing");
  EXPECT_EQ(with([](nlohmann::json& c) { c["camera"]["height"] = -3; }),
            "scene.json: camera.height: expected a positive integer");
  EXPECT_EQ(with([](nlohmann::json& c) { c["camera"].erase("T_world_camera"); }),
            "scene.json: camera.T_world_camera: missing (the camera's pose, a 4x4 matrix)");
  EXPECT_NE(with([](nlohmann::json& c) {
              c["camera"]["T_world_camera"][0][0] = 2.0;
            }).find("camera.T_world_camera: the rotation part is not orthonormal"),
            std::string::npos);
  EXPECT_EQ(with([](nlohmann::json& c) {
              c["camera"]["dist"] = {0.1, 0.2};
            }),
            "scene.json: camera.dist: expected [k1, k2, p1, p2, k3] (4 or 5 numbers), got 2");
  EXPECT_EQ(with([](nlohmann::json& c) { c["pixels"][3] = {1.0}; }),
            "scene.json: pixels[3]: expected [u, v]");
  EXPECT_EQ(with([](nlohmann::json& c) { c.erase("pixels"); }), "scene.json: pixels: missing");
  EXPECT_EQ(with([](nlohmann::json& c) {
              c["depth_z"] = {1.0, 2.0};
            }),
            "scene.json: depth_z: expected one value per pixel (40), got 2");
  EXPECT_EQ(with([](nlohmann::json& c) { c["range"][4] = nullptr; }),
            "scene.json: range[4]: expected a number");
  EXPECT_EQ(with([](nlohmann::json& c) {
              c["plane"]["normal"] = {0, 0, 0};
            }),
            "scene.json: plane.normal: must be a non-zero finite vector");
  EXPECT_EQ(with([](nlohmann::json& c) { c["plane"].erase("point"); }),
            "scene.json: plane.point: missing");
  EXPECT_EQ(with([](nlohmann::json& c) {
              c.erase("camera");
              c["camera_file"] = "cam.yaml";
            }),
            "scene.json: camera_file: not allowed here (no directory to resolve it in)");
  EXPECT_NE(ReadError("{\"pixels\": [[1, 2],\n [3 4]]}")
                .find("scene.json: invalid JSON: parse error at line 2"),
            std::string::npos);
  EXPECT_EQ(ReadError("[1, 2]"), "scene.json: expected a JSON object at the top level");
  EXPECT_EQ(ReadError(""), "scene.json: empty file");
  EXPECT_NE(
      ReadError("{\"pixels\": [[1e999, 2]]}").find("scene.json: invalid JSON: number overflow"),
      std::string::npos);
}

int RunCli(const std::string& arguments, const std::string& stderr_path) {
  const std::string command = std::string(SDDT_CLI_PATH) + " " + arguments + " 2> " + stderr_path;
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

TEST(ProjectCli, WritesJsonThatIsASketchAndCsv) {
  std::mt19937 rng(9);
  const SyntheticScene s = MakeSynthetic(rng, true);
  TempDir dir;
  WriteText(dir.File("scene.json"), SceneJson(s).dump(1));
  const std::string err = dir.File("err.txt");
  ASSERT_EQ(RunCli("project --scene " + dir.File("scene.json") + " --depth range -o " +
                       dir.File("out.json"),
                   err),
            0)
      << Slurp(err);
  const nlohmann::json out = nlohmann::json::parse(Slurp(dir.File("out.json")));
  for (const char* key : {"world_points", "surface_points", "points", "T_world_surface"}) {
    EXPECT_TRUE(out.contains(key)) << key;
  }
  ASSERT_EQ(out["world_points"].size(), 40u);
  const double scale = 10.0;
  for (int i = 0; i < 40; ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(out["world_points"][i][k].get<double>(), s.p_W(k, i), 1e-9 * scale);
    }
  }
  EXPECT_EQ(out["T_world_surface"].size(), 4u);
  EXPECT_EQ(out["T_world_surface"][3], nlohmann::json({0.0, 0.0, 0.0, 1.0}));
  // The JSON output and the CSV output are sketches for the sketch reader, with the same points.
  const Sketch from_json = ReadSketch(dir.File("out.json"));
  ASSERT_EQ(from_json.points.cols(), 40);
  ASSERT_EQ(RunCli("project --scene " + dir.File("scene.json") + " -o " + dir.File("out.csv"), err),
            0)
      << Slurp(err);
  const Sketch from_csv = ReadSketch(dir.File("out.csv"));
  ASSERT_EQ(from_csv.points.cols(), 40);
  EXPECT_LE((from_csv.points - from_json.points).cwiseAbs().maxCoeff(), 1e-9 * scale);

  // A bad pixel: exit 1 and the message names the file and the pixel.
  nlohmann::json bad = SceneJson(s);
  bad["pixels"][7] = {-20.0, 5.0};
  WriteText(dir.File("bad.json"), bad.dump());
  EXPECT_EQ(
      RunCli("project --scene " + dir.File("bad.json") + " -o " + dir.File("bad_out.json"), err),
      1);
  const std::string message = Slurp(err);
  EXPECT_NE(message.find("bad.json: pixel 7"), std::string::npos) << message;
  EXPECT_FALSE(std::filesystem::exists(dir.File("bad_out.json")));
  EXPECT_EQ(
      RunCli("project --scene " + dir.File("scene.json") + " --depth sideways -o x.json", err), 2);
}

}  // namespace
}  // namespace sddt
