// The core subcommands end to end through the real `sddt` program: init -> info -> rollout ->
// cycle, their output formats, and the exit codes for bad files (1) and usage errors (2).
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "testing/cli.hpp"
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sddt/model.hpp"
#include "sddt/policy.hpp"
#include "sddt/rollout.hpp"

namespace sddt {
namespace {

namespace fs = std::filesystem;

using Result = testing::CliResult;

class CliCore : public testing::CliTest {
 protected:
  static std::string Read(const std::string& path) { return testing::ReadFile(path); }

  static std::vector<std::vector<double>> ReadCsv(const std::string& path, std::string* header) {
    std::ifstream in(path);
    std::getline(in, *header);
    std::vector<std::vector<double>> rows;
    std::string line;
    while (std::getline(in, line)) {
      std::vector<double> row;
      std::istringstream fields(line);
      std::string field;
      while (std::getline(fields, field, ',')) row.push_back(std::stod(field));
      rows.push_back(row);
    }
    return rows;
  }

  // A 64-point circle of radius 50 about (100, 100), as a sketch file.
  std::string WriteCircleCsv() const {
    const std::string csv = Path("circle.csv");
    std::ofstream out(csv);
    out << "x,y\n";
    for (int k = 0; k < 64; ++k) {
      const double a = 2 * 3.14159265358979 * k / 64;
      out << 100 + 50 * std::cos(a) << "," << 100 + 50 * std::sin(a) << "\n";
    }
    return csv;
  }
};

TEST_F(CliCore, InitInfoRolloutCycle) {
  const std::string model = Path("model.json");
  Result r = Run("init --radius 2 --centre 1,1 --blocks 2 --width 8 -o '" + model + "'");
  ASSERT_EQ(r.code, 0) << r.err;

  r = Run("info '" + model + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("2 blocks"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("verdict: consistent"), std::string::npos) << r.out;

  r = Run("info '" + model + "' --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json info = nlohmann::json::parse(r.out);
  const Model loaded = LoadModel(model);
  EXPECT_EQ(info["parameter_count"].get<long>(), loaded.parameters.size());
  EXPECT_EQ(info["architecture"]["blocks"], 2);
  EXPECT_EQ(info["normalisation"]["scale"], 2.0);
  EXPECT_TRUE(info["floquet"]["consistent"].get<bool>());
  EXPECT_NEAR(info["floquet"]["numerical"][0].get<double>(), 1.0, 1e-6);

  const std::string traj = Path("traj.csv");
  r = Run("rollout '" + model + "' --start 3,0.5,1 --start -1.5,0,2 --duration 2 --dt 0.1 -o '" +
          traj + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  std::string header;
  auto rows = ReadCsv(traj, &header);
  EXPECT_EQ(header, "traj,t,x,y,z");
  ASSERT_EQ(rows.size(), 2u * 21u);
  EXPECT_EQ(rows[0], (std::vector<double>{0, 0, 3, 0.5, 1}));
  EXPECT_EQ(rows[21], (std::vector<double>{1, 0, -1.5, 0, 2}));
  EXPECT_EQ(rows[20][0], 0.0);
  EXPECT_EQ(rows[20][1], 2.0);
  // The library gives the same numbers (the command's default method is exact).
  RolloutOptions options;
  options.duration = 2.0;
  options.dt = 0.1;
  options.method = RolloutOptions::Method::kExact;
  const Trajectory expected =
      Rollout(Policy(loaded), Eigen::Matrix3Xd(Eigen::Vector3d(3, 0.5, 1)), options)[0];
  for (int k = 0; k <= 20; ++k) {
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(rows[k][2 + i], expected.x(i, k), 1e-14);
  }

  r = Run("rollout '" + model + "' --start 3,0.5,1 --duration 1 --method dopri5 -o '" + traj + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  rows = ReadCsv(traj, &header);
  EXPECT_EQ(rows.size(), 101u);

  const std::string cycle = Path("cycle.csv");
  r = Run("cycle '" + model + "' --samples 50 -o '" + cycle + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  rows = ReadCsv(cycle, &header);
  EXPECT_EQ(header, "x,y");
  ASSERT_EQ(rows.size(), 50u);
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), 2u);
    EXPECT_NEAR(std::hypot(row[0] - 1.0, row[1] - 1.0), 2.0, 1e-12);
  }
  EXPECT_NEAR(rows[0][0], 3.0, 1e-12);
  EXPECT_NEAR(rows[0][1], 1.0, 1e-12);
  // No temporary files are left next to the outputs.
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << entry.path();
  }
}

// OpenCV's image codecs (imgcodecs, videoio: about 200 libraries with FFmpeg and GDAL) are loaded
// only when an image is read or written: a command on a sketch file starts without them, one on an
// image loads geometry's codecs module and decodes it. The loader's own log (LD_DEBUG=files)
// names every object it opens.
TEST_F(CliCore, StartsWithoutTheImageCodecsAndLoadsThemForAnImage) {
  const std::string csv = WriteCircleCsv();
  const Result sketch = Run("validate '" + csv + "'", "LD_DEBUG=files");
  ASSERT_EQ(sketch.code, 0) << sketch.out << sketch.err;
  EXPECT_EQ(sketch.err.find("libopencv_imgcodecs"), std::string::npos);
  EXPECT_EQ(sketch.err.find("libopencv_videoio"), std::string::npos);
  EXPECT_EQ(sketch.err.find("libsddt_codecs"), std::string::npos);

  cv::Mat image(200, 200, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::circle(image, {100, 100}, 60, cv::Scalar(0, 0, 0), cv::FILLED);
  const std::string png = Path("disc.png");
  ASSERT_TRUE(cv::imwrite(png, image));
  const Result read = Run("validate '" + png + "' --json", "LD_DEBUG=files");
  ASSERT_EQ(read.code, 0) << read.err;
  EXPECT_NE(read.err.find("libsddt_codecs.so"), std::string::npos);
  EXPECT_NE(read.err.find("libopencv_imgcodecs"), std::string::npos);
  const nlohmann::json report = nlohmann::json::parse(read.out);
  EXPECT_TRUE(report["admissible"].get<bool>()) << read.out;
  // The disc's outline, about 2 pi 60 long (its pixel staircase adds about 5 %).
  EXPECT_NEAR(report["perimeter"].get<double>(), 2 * 3.14159265358979 * 60, 30.0) << read.out;
}

// The figures and the sketch window (Qt through OpenCV's highgui) and the arms (KDL, urdfdom,
// ROS's console) live in the helper programs sddt-viz and sddt-robot: `sddt validate` and
// `sddt fit` start without them, and `sddt plot` / `sddt execute` run the helper that has them.
TEST_F(CliCore, RunsTheFigureAndRobotCommandsInHelperPrograms) {
  const std::string csv = WriteCircleCsv();
  const std::vector<std::string> heavy = {"libsddt_viz",       "libsddt_robot", "libQt5Core",
                                          "libopencv_highgui", "liborocos-kdl", "librosconsole"};
  const Result validate = Run("validate '" + csv + "'", "LD_DEBUG=files");
  ASSERT_EQ(validate.code, 0) << validate.out << validate.err;
  for (const std::string& library : heavy) {
    EXPECT_EQ(validate.err.find(library), std::string::npos) << library;
  }

  const std::string model = Path("model.json");
  SaveModel(Model::Identity(1.0), model);
  const std::string png = Path("cycles.png");
  const Result plot = Run("plot '" + model + "' --kind cycles -o '" + png + "'", "LD_DEBUG=files");
  ASSERT_EQ(plot.code, 0) << plot.err.substr(plot.err.size() > 2000 ? plot.err.size() - 2000 : 0);
  EXPECT_NE(plot.err.find("libsddt_viz"), std::string::npos);
  EXPECT_FALSE(cv::imread(png).empty());
  // Arguments reach the helper verbatim: a `--` before the positional ones, as the command
  // accepted when it ran in sddt itself.
  const std::string png2 = Path("cycles2.png");
  const Result dashes = Run("plot --kind cycles -o '" + png2 + "' -- '" + model + "'");
  ASSERT_EQ(dashes.code, 0) << dashes.err;
  EXPECT_FALSE(cv::imread(png2).empty());

  // The helper's usage names the command typed, and its errors keep sddt's exit codes.
  const Result help = Run("execute --help");
  EXPECT_EQ(help.code, 0) << help.err;
  EXPECT_NE(help.out.find("Usage: sddt execute"), std::string::npos) << help.out;
  const Result missing = Run("execute '" + Path("absent.json") +
                             "' --robot panda --duration 1 -o '" + Path("run.json") + "'");
  EXPECT_EQ(missing.code, 1) << missing.err;
  EXPECT_NE(missing.err.find("absent.json"), std::string::npos) << missing.err;
}

TEST_F(CliCore, WorldStartsGoThroughTheSurfaceFrame) {
  Model model = Model::Identity(1.0);
  model.X_WS.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()).toRotationMatrix();
  model.X_WS.translation() = Eigen::Vector3d(0.0, 1.0, 0.0);
  const std::string path = Path("model.json");
  SaveModel(model, path);
  const Eigen::Vector3d p_W = model.X_WS * Eigen::Vector3d(2.0, 0.5, 0.0);
  std::ostringstream start;
  start.precision(17);
  start << p_W.x() << "," << p_W.y() << "," << p_W.z();
  const std::string traj = Path("traj.csv");
  const Result r = Run("rollout '" + path + "' --world --start=" + start.str() +
                       " --duration 1 -o '" + traj + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  std::string header;
  const auto rows = ReadCsv(traj, &header);
  ASSERT_EQ(rows.size(), 101u);
  RolloutOptions options;
  options.duration = 1.0;
  options.method = RolloutOptions::Method::kExact;
  const Trajectory surface =
      Rollout(Policy(model), Eigen::Matrix3Xd(Eigen::Vector3d(2.0, 0.5, 0.0)), options)[0];
  const Eigen::Vector3d end_W = model.X_WS * Eigen::Vector3d(surface.x.col(100));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(rows[100][2 + i], end_W[i], 1e-12);
}

TEST_F(CliCore, BadFilesExitOne) {
  const std::string bad = Path("bad.json");
  std::ofstream(bad) << "{\"format\": \"sddt-model\", \"version\": 7}";
  for (const std::string& command :
       {"info '" + bad + "'", "cycle '" + bad + "' -o '" + Path("c.csv") + "'",
        "rollout '" + bad + "' --start 1,0,0 --duration 1 -o '" + Path("t.csv") + "'"}) {
    const Result r = Run(command);
    EXPECT_EQ(r.code, 1) << command;
    EXPECT_NE(r.err.find("field 'version'"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(Path("c.csv")));
  EXPECT_FALSE(fs::exists(Path("t.csv")));
  std::ofstream(Path("text.json")) << "hello";
  Result r = Run("info '" + Path("text.json") + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("not valid JSON"), std::string::npos) << r.err;
  r = Run("info '" + Path("absent.json") + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("absent.json"), std::string::npos) << r.err;
  // A model whose rollout diverges fails cleanly too (exit 1, no NaN in any file): RK4 that far
  // out (the exact default converges there).
  const std::string model = Path("model.json");
  ASSERT_EQ(Run("init --radius 1 --blocks 1 --width 2 -o '" + model + "'").code, 0);
  r = Run("rollout '" + model + "' --start 1000,0,0 --duration 1 --dt 0.5 --method rk4 -o '" +
          Path("t.csv") + "'");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.err.find("non-finite"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Path("t.csv")));
}

// Hostile model files (each well-formed JSON): every subcommand that reads a model exits 1 within
// seconds with the file and the field in the message, and writes nothing. Before: a SIGSEGV for a
// wrapping parameter count, a hang for scale 1e308, "Hausdorff distance inf" with exit 0, a cycle
// of eight identical points, or 2^64 - 1 read as direction -1.
TEST_F(CliCore, HostileModelsExitOneQuicklyAndWriteNothing) {
  // init with a parameter count past the limit (it wrapped an int: SIGSEGV).
  const Result big = Run("init --blocks 16 --width 4096 --depth 16 -o '" + Path("x.json") + "'");
  EXPECT_EQ(big.code, 1) << big.err;
  EXPECT_NE(big.err.find("8055554112 parameters"), std::string::npos) << big.err;
  EXPECT_NE(big.err.find("at most 8388608"), std::string::npos) << big.err;
  EXPECT_FALSE(fs::exists(Path("x.json")));
  const std::string good = Path("good.json");
  ASSERT_EQ(Run("init --radius 2 --blocks 2 --width 4 -o '" + good + "'").code, 0);
  const nlohmann::json valid = nlohmann::json::parse(Read(good));
  struct Hostile {
    const char* name;
    std::function<std::string(nlohmann::json)> text;
    std::string expected;
  };
  const std::vector<Hostile> cases = {
      {"params_overflow",
       [](nlohmann::json j) {
         j["architecture"]["blocks"] = 16;
         j["architecture"]["width"] = 4096;
         j["architecture"]["depth"] = 16;
         return j.dump();
       },
       "field 'architecture': the architecture has 8055554112 parameters"},
      {"scale_1e308",
       [](nlohmann::json j) {
         j["normalisation"]["scale"] = 1e308;
         return j.dump();
       },
       "field 'normalisation.scale': expected a number in [1e-12, 1e+12], found 1e+308"},
      {"radius_1e308",
       [](nlohmann::json j) {
         j["base"]["radius"] = 1e308;
         return j.dump();
       },
       "field 'base.radius'"},
      {"weights_1e200",
       [](nlohmann::json j) {
         for (auto& p : j["parameters"]) p = 1e200;
         return j.dump();
       },
       "field 'parameters': the model's learned cycle is unusable"},
      {"direction_2p64m1",
       [](nlohmann::json j) {
         j["base"]["direction"] = "@";
         std::string text = j.dump();
         text.replace(text.find("\"@\""), 3, "18446744073709551615");
         return text;
       },
       "field 'base.direction': expected +1 or -1, found 18446744073709551615"},
  };
  const std::string sketch = std::string(SDDT_SOURCE_DIR) + "/datasets/silhouettes/star.csv";
  const std::string scene = std::string(SDDT_SOURCE_DIR) + "/datasets/scenes/star-wall-oblique.json";
  for (const Hostile& c : cases) {
    const std::string model = Path(std::string(c.name) + ".json");
    std::ofstream(model) << c.text(valid);
    const std::string out = Path("out");
    for (const std::string& command :
         {"info '" + model + "'", "info --json '" + model + "'",
          "cycle '" + model + "' --samples 8 -o '" + out + ".csv'",
          "rollout '" + model + "' --start 1,0,0 --duration 1 -o '" + out + ".csv'",
          "eval '" + model + "' '" + sketch + "'", "eval --json '" + model + "' '" + sketch + "'",
          "plot '" + model + "' --sketch '" + sketch + "' -o '" + out + ".png'",
          "plot '" + model + "' --kind all -o '" + out + ".png'",
          "overlay '" + model + "' --scene '" + scene + "' -o '" + out + ".png'",
          "gallery '" + model + "' '" + sketch + "' -o '" + out + ".png'"}) {
      const auto start = std::chrono::steady_clock::now();
      const Result r = Run(command);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      EXPECT_EQ(r.code, 1) << command << "\n" << r.out << r.err;
      EXPECT_NE(r.err.find(model + ": " + c.expected), std::string::npos) << command << "\n" << r.err;
      EXPECT_EQ(r.out.find("inf"), std::string::npos) << command << "\n" << r.out;
      EXPECT_LT(seconds, 10.0) << command;
      EXPECT_FALSE(fs::exists(out + ".csv")) << command;
      EXPECT_FALSE(fs::exists(out + ".png")) << command;
    }
  }
}

// A network that passes the parameter limit but whose fit would need tens of GiB for the
// constraint Jacobian is refused before anything is allocated (64-bit size, a stated bound).
TEST_F(CliCore, FitRefusesANetworkPastTheMemoryBound) {
  const std::string sketch = std::string(SDDT_SOURCE_DIR) + "/datasets/silhouettes/star.csv";
  // The epigraph backends' dense live-row Jacobian (3 x 160 rows of 4.3 million doubles).
  const Result r = Run("fit '" + sketch + "' --solver ipopt --width 512 --depth 2 -q -o '" +
                       Path("m.json") + "'");
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("4333600 parameters"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("at most 4096 MiB"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Path("m.json")));
}

TEST_F(CliCore, UsageErrorsExitTwo) {
  const std::string model = Path("model.json");
  ASSERT_EQ(Run("init --radius 1 --blocks 1 --width 2 -o '" + model + "'").code, 0);
  const std::string out = " -o '" + Path("t.csv") + "'";
  for (const std::string& args :
       {std::string("info"), "rollout '" + model + "' --start 1,0,0" + out,
        "rollout '" + model + "' --start 1,0 --duration 1" + out,
        "rollout '" + model + "' --start 1,0,zero --duration 1" + out,
        "rollout '" + model + "' --start 1,0,0 --duration -1" + out,
        "rollout '" + model + "' --start 1,0,0 --duration 1 --method euler" + out,
        "rollout '" + model + "' --duration 1" + out, "cycle '" + model + "' --samples 0" + out,
        "cycle '" + model + "'", "info '" + model + "' --no-such-flag"}) {
    const Result r = Run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(Path("t.csv")));
  for (const char* sub : {"info", "rollout", "cycle", "init"}) {
    const Result r = Run(std::string(sub) + " --help");
    EXPECT_EQ(r.code, 0) << sub;
    EXPECT_NE(r.out.find("--"), std::string::npos) << sub;
  }
}

}  // namespace
}  // namespace sddt
