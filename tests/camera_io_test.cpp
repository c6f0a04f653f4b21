// Camera files: scene JSON, ROS camera_info YAML and OpenCV calibration YAML/XML (the latter two
// written by cv::FileStorage itself) give the same camera and the same projection.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include "testing/temp_dir.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "fuzz/fuzz_bodies.hpp"
#include "sddt/camera.hpp"
#include "sddt/error.hpp"
#include "sddt/projector.hpp"

namespace sddt {
namespace {

// A temporary directory named after this test file.
class TempDir : public testing::TempDir {
 public:
  TempDir() : testing::TempDir("sddt_camera_io_test") {}
};
using testing::WriteText;

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

PinholeCamera Camera() {
  PinholeCamera camera;
  camera.width = 1280;
  camera.height = 720;
  // Digits that do not survive a 6-digit round trip, to catch lossy formatting.
  camera.K << 1012.3456789012345, 0, 641.12345678901234, 0, 1009.8765432109876, 359.87654321098765,
      0, 0, 1;
  camera.dist << -0.28340811217029, 0.07395907389290132, 0.00019359502405, 1.7618711454e-05,
      -0.0100113741343;
  return camera;
}

std::string G17(double x) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", x);
  return buffer;
}

// As ROS's camera_calibration_parsers writes it.
std::string RosYaml(const PinholeCamera& c) {
  std::string k, d;
  for (int i = 0; i < 9; ++i) k += (i ? ", " : "") + G17(c.K(i / 3, i % 3));
  for (int i = 0; i < 5; ++i) d += (i ? ", " : "") + G17(c.dist(i));
  return "image_width: " + std::to_string(c.width) + "\nimage_height: " + std::to_string(c.height) +
         "\ncamera_name: narrow_stereo\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [" + k +
         "]\ndistortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n  data: "
         "[" +
         d +
         "]\nrectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
         "projection_matrix:\n  rows: 3\n  cols: 4\n  data: [1000, 0, 640, 0, 0, 1000, 360, 0, 0, "
         "0, 1, 0]\n";
}

// As OpenCV's calibration sample writes it.
void WriteOpenCv(const PinholeCamera& c, const std::string& path) {
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  cv::Mat K(3, 3, CV_64F), D(5, 1, CV_64F);
  for (int i = 0; i < 9; ++i) K.at<double>(i / 3, i % 3) = c.K(i / 3, i % 3);
  for (int i = 0; i < 5; ++i) D.at<double>(i) = c.dist(i);
  fs << "calibration_time"
     << "Sat Dec 12 2026";
  fs << "image_width" << c.width << "image_height" << c.height;
  fs << "camera_matrix" << K << "distortion_coefficients" << D;
  fs << "avg_reprojection_error" << 0.21;
}

TEST(CameraIo, TheThreeFormatsGiveIdenticalCamerasAndProjections) {
  const PinholeCamera truth = Camera();
  TempDir dir;
  WriteText(dir.File("camera.json"), CameraToJson(truth));
  WriteText(dir.File("ros.yaml"), RosYaml(truth));
  WriteOpenCv(truth, dir.File("opencv.yaml"));
  WriteOpenCv(truth, dir.File("opencv.xml"));
  ASSERT_NE(Slurp(dir.File("opencv.yaml")).find("!!opencv-matrix"), std::string::npos);

  // A scene that references each file, with the pose alongside.
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  X_WC.translation() << 0.5, -1.0, -4.0;
  nlohmann::json T = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    T.push_back(
        {X_WC.matrix()(r, 0), X_WC.matrix()(r, 1), X_WC.matrix()(r, 2), X_WC.matrix()(r, 3)});
  }
  nlohmann::json scene;
  scene["T_world_camera"] = T;
  scene["plane"] = {{"point", {0.0, 0.0, 0.0}}, {"normal", {0.1, -0.2, 1.0}}};
  scene["pixels"] = {
      {100.5, 80.25}, {1200.0, 90.0}, {1100.0, 700.0}, {150.0, 650.0}, {640.0, 360.0}};

  std::vector<Projection> projections;
  for (const char* file : {"camera.json", "ros.yaml", "opencv.yaml", "opencv.xml"}) {
    SCOPED_TRACE(file);
    const PinholeCamera camera = ReadCameraFile(dir.File(file));
    EXPECT_EQ(camera.width, truth.width);
    EXPECT_EQ(camera.height, truth.height);
    EXPECT_EQ(camera.K, truth.K);
    EXPECT_EQ(camera.dist, truth.dist);
    scene["camera_file"] = file;  // relative to the scene file
    WriteText(dir.File(std::string("scene_") + file + ".json"), scene.dump());
    const Scene read = ReadScene(dir.File(std::string("scene_") + file + ".json"));
    EXPECT_LE((read.camera.X_WC.matrix() - X_WC.matrix()).cwiseAbs().maxCoeff(), 1e-15);
    projections.push_back(ProjectPixels(read, DepthMode::kPlane));
  }
  for (std::size_t i = 1; i < projections.size(); ++i) {
    EXPECT_EQ(projections[i].p_W, projections[0].p_W);
    EXPECT_EQ(projections[i].surface_points, projections[0].surface_points);
    EXPECT_TRUE(projections[i].X_WS.isApprox(projections[0].X_WS, 0.0));
  }

  // --camera replaces the scene's intrinsics and keeps its pose.
  nlohmann::json inline_scene = scene;
  inline_scene.erase("camera_file");
  inline_scene.erase("T_world_camera");
  nlohmann::json wrong = nlohmann::json::parse(CameraToJson(truth));
  wrong["K"][0][0] = 500.0;
  wrong["T_world_camera"] = T;
  inline_scene["camera"] = wrong;
  WriteText(dir.File("inline.json"), inline_scene.dump());
  const Scene overridden = ReadScene(dir.File("inline.json"), dir.File("ros.yaml"));
  EXPECT_EQ(overridden.camera.K, truth.K);
  EXPECT_EQ(ProjectPixels(overridden, DepthMode::kPlane).p_W, projections[0].p_W);

  const std::string command = std::string(SDDT_CLI_PATH) + " project --scene " +
                              dir.File("inline.json") + " --camera " + dir.File("opencv.xml") +
                              " -o " + dir.File("out.csv") + " > /dev/null 2>&1";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_EQ(Slurp(dir.File("out.csv")), ProjectionToCsv(projections[0]));
}

std::string CameraError(const std::string& text, const std::string& name) {
  try {
    ReadCameraText(text, name);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(CameraIo, RosYamlErrorsNameTheFieldOrLine) {
  const std::string good = RosYaml(Camera());
  EXPECT_EQ(CameraError(good, "ros.yaml"), "(no error)");
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  };
  EXPECT_EQ(CameraError(replace("image_width: 1280", "image_width: wide"), "ros.yaml"),
            "ros.yaml: image_width: expected a positive integer");
  EXPECT_EQ(CameraError(replace("camera_matrix:", "camera_matrx:"), "ros.yaml"),
            "ros.yaml: camera_matrix: missing");
  EXPECT_EQ(CameraError(replace("data: [1012", "data: [7, 1012"), "ros.yaml"),
            "ros.yaml: camera_matrix.data: expected rows x cols = 3x3 numbers, got 10");
  EXPECT_EQ(CameraError(replace("plumb_bob", "equidistant"), "ros.yaml"),
            "ros.yaml: distortion_model: 'equidistant' is not supported (expected plumb_bob: "
            "OpenCV's [k1, k2, p1, p2, k3])");
  // A syntax error reports the line of the ROS file itself (not of the header prepended for
  // OpenCV).
  const std::string broken = replace("  cols: 3\n  data: [1012", "  cols: 3\n    data: [1012");
  EXPECT_EQ(CameraError(broken, "ros.yaml"), "ros.yaml: line 7: Incorrect indentation");
  EXPECT_EQ(CameraError("", "ros.yaml"), "ros.yaml: empty file");
  EXPECT_EQ(CameraError(replace(", 0, 641", ", 0.5, 641"), "ros.yaml"),
            "ros.yaml: K[0][1]: skew must be 0 (OpenCV's pinhole model has none)");
}

TEST(CameraIo, JsonCameraFileAndAliases) {
  EXPECT_EQ(CameraError("{\"width\": 10, \"height\": 10}", "cam.json"), "cam.json: K: missing");
  bool has_pose = true;
  const PinholeCamera c = ReadCameraText(
      "{\"camera\": {\"width\": 4, \"height\": 3, \"K\": [[2,0,1],[0,2,1],[0,0,1]]}}", "c.json",
      CameraFileFormat::kAuto, &has_pose);
  EXPECT_FALSE(has_pose);
  EXPECT_TRUE(c.dist.isZero());
  // The interactive calibration tool's names, and a higher-order model whose extra terms are 0.
  const std::string yaml =
      "%YAML:1.0\ncameraResolution: [ 4, 3 ]\ncameraMatrix: !!opencv-matrix\n   rows: 3\n   cols: "
      "3\n   dt: d\n   data: [ 2., 0., 1., 0., 2., 1., 0., 0., 1. ]\ndist_coeffs: "
      "!!opencv-matrix\n "
      "  rows: 1\n   cols: 8\n   dt: d\n   data: [ 0.1, 0., 0., 0., 0., 0., 0., 0. ]\n";
  const PinholeCamera alias = ReadCameraText(yaml, "calib.yml");
  EXPECT_EQ(alias.width, 4);
  EXPECT_EQ(alias.K, c.K);
  EXPECT_EQ(alias.dist(0), 0.1);
  std::string nonzero = yaml;
  nonzero.replace(nonzero.find("0., 0., 0., 0., 0. ]"), 20, "0., 0., 0., 0., 0.5 ]");
  EXPECT_EQ(CameraError(nonzero, "calib.yml"),
            "calib.yml: dist_coeffs[7]: only OpenCV's 5-coefficient model [k1, k2, p1, p2, k3] is "
            "supported; the higher-order coefficients must be 0");
  const std::string xml_error =
      CameraError("<?xml version=\"1.0\"?>\n<opencv_storage>\n<a>1</b>\n", "c.xml");
  EXPECT_EQ(xml_error, "c.xml: line 4: unexpected end of data");  // a truncated file
}

// Every fuzz corpus file and every kept crash (tests/fuzz/regressions) through the fuzz targets'
// bodies: a reader either succeeds with a valid result or throws sddt::Error.
TEST(FuzzCorpus, ReplaysWithoutCrashing) {
  const std::filesystem::path fuzz = std::filesystem::path(SDDT_SOURCE_DIR) / "tests" / "fuzz";
  int replayed = 0;
  for (const char* top : {"corpus", "regressions"}) {
    for (const char* target : {"scene", "camera", "sketch"}) {
      const std::filesystem::path dir = fuzz / top / target;
      if (!std::filesystem::is_directory(dir)) continue;
      for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        const std::string bytes = Slurp(entry.path().string());
        const auto* data = reinterpret_cast<const std::uint8_t*>(bytes.data());
        SCOPED_TRACE(entry.path().string());
        if (std::string(target) == "scene") fuzz::FuzzScene(data, bytes.size());
        if (std::string(target) == "camera") fuzz::FuzzCamera(data, bytes.size());
#ifdef SDDT_FUZZ_HAVE_SKETCH
        if (std::string(target) == "sketch") fuzz::FuzzSketch(data, bytes.size());
#endif
        ++replayed;
      }
    }
  }
  EXPECT_GE(replayed, 10);
}

}  // namespace
}  // namespace sddt
