// The committed silhouette dataset (datasets/): manifests agree with the files, the paper's shapes
// are there, every outline and variant gets the verdict its manifest states from `sddt validate`,
// and the scenes are well formed and geometrically consistent (OpenCV reprojects their ground
// truth onto their pixels).
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "sddt/admissibility.hpp"
#include "sddt/projector.hpp"
#include "sddt/sketch.hpp"

namespace {

using json = nlohmann::json;

const std::string kDatasets = std::string(SDDT_SOURCE_DIR) + "/datasets";

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot open " << path;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> Split(const std::string& line, char sep) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, sep)) cells.push_back(cell);
  if (!line.empty() && line.back() == sep) cells.emplace_back();
  return cells;
}

// A manifest: header names -> cells per row. Descriptions (last column) never hold commas.
struct Table {
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
};

Table ReadTable(const std::string& path) {
  Table table;
  std::istringstream in(ReadText(path));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> cells = Split(line, ',');
    if (table.header.empty()) {
      table.header = cells;
      continue;
    }
    EXPECT_EQ(cells.size(), table.header.size()) << path << ": '" << line << "'";
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < table.header.size() && i < cells.size(); ++i) {
      row[table.header[i]] = cells[i];
    }
    table.rows.push_back(row);
  }
  return table;
}

struct Point {
  double x, y;
};

// Outline CSV: an "x,y" header then two finite numbers per line.
std::vector<Point> ReadOutline(const std::string& path) {
  std::vector<Point> points;
  std::istringstream in(ReadText(path));
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    if (number == 1 && line == "x,y") continue;
    const std::vector<std::string> cells = Split(line, ',');
    EXPECT_EQ(cells.size(), 2u) << path << ":" << number;
    if (cells.size() != 2) continue;
    size_t used = 0;
    const double x = std::stod(cells[0], &used);
    EXPECT_EQ(used, cells[0].size()) << path << ":" << number;
    const double y = std::stod(cells[1], &used);
    EXPECT_EQ(used, cells[1].size()) << path << ":" << number;
    EXPECT_TRUE(std::isfinite(x) && std::isfinite(y)) << path << ":" << number;
    points.push_back({x, y});
  }
  return points;
}

double BoxDiagonal(const std::vector<Point>& points) {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const Point& p : points) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  return std::hypot(x1 - x0, y1 - y0);
}

double SignedArea(const std::vector<Point>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const Point& q = p[(i + 1) % p.size()];
    a += p[i].x * q.y - q.x * p[i].y;
  }
  return a / 2;
}

// Exit code of `sddt validate PATH --json` (output discarded). Used for the variants, whose
// verdicts are part of the dataset; the silhouettes go through the library (one process each
// would make the test slow).
int ValidateExitCode(const std::string& path) {
  const std::string command =
      std::string("\"") + SDDT_CLI_PATH + "\" validate \"" + path + "\" --json > /dev/null 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(DatasetTest, SilhouetteManifestMatchesFiles) {
  const Table manifest = ReadTable(kDatasets + "/silhouettes/manifest.csv");
  const std::vector<std::string> expected_header = {
      "name", "set", "icon", "licence", "role", "points", "bbox_diagonal", "morphology"};
  ASSERT_EQ(manifest.header, expected_header);
  std::set<std::string> names;
  int extras = 0;
  for (const auto& row : manifest.rows) {
    const std::string& name = row.at("name");
    SCOPED_TRACE(name);
    EXPECT_TRUE(names.insert(name).second) << "duplicate";
    const std::vector<Point> points = ReadOutline(kDatasets + "/silhouettes/" + name + ".csv");
    EXPECT_EQ(points.size(), std::stoul(row.at("points")));
    EXPECT_NEAR(BoxDiagonal(points), std::stod(row.at("bbox_diagonal")), 1e-5);
    // Pixel units of a 512 px raster: a real shape spans a good part of it.
    EXPECT_GT(BoxDiagonal(points), 100.0);
    EXPECT_LT(BoxDiagonal(points), 512.0 * std::sqrt(2.0));
    EXPECT_GE(points.size(), 50u);
    EXPECT_GT(std::abs(SignedArea(points)), 1000.0);
    const std::string& set = row.at("set");
    EXPECT_TRUE(set == "game-icons" || set == "mdi") << set;
    EXPECT_EQ(row.at("licence"), set == "mdi" ? "Apache-2.0" : "CC-BY-3.0");
    const std::string& role = row.at("role");
    EXPECT_TRUE(role == "paper" || role == "extra") << role;
    if (role == "extra") ++extras;
    const std::string& morphology = row.at("morphology");
    EXPECT_TRUE(morphology == "none" || morphology.rfind("close=", 0) == 0 ||
                morphology.rfind("open=", 0) == 0)
        << morphology;
  }
  EXPECT_GE(extras, 35) << "about 40 extra shapes expected";
}

TEST(DatasetTest, PaperShapesArePresent) {
  const Table manifest = ReadTable(kDatasets + "/silhouettes/manifest.csv");
  std::map<std::string, std::string> role_of;
  for (const auto& row : manifest.rows) role_of[row.at("name")] = row.at("role");
  for (const char* name :
       {"whale", "dog", "flower", "eagle", "star", "knight", "arrow", "pentagon"}) {
    ASSERT_TRUE(role_of.count(name)) << name << " missing";
    EXPECT_EQ(role_of[name], "paper") << name;
  }
}

TEST(DatasetTest, AttributionNamesEveryGameIcon) {
  const Table manifest = ReadTable(kDatasets + "/silhouettes/manifest.csv");
  const std::string attribution = ReadText(kDatasets + "/ATTRIBUTION.md");
  EXPECT_NE(attribution.find("CC BY 3.0"), std::string::npos);
  EXPECT_NE(attribution.find("Apache"), std::string::npos);
  for (const auto& row : manifest.rows) {
    const std::string entry = "| " + row.at("name") + " | ";
    EXPECT_NE(attribution.find(entry), std::string::npos) << row.at("name");
  }
}

TEST(DatasetTest, EverySilhouetteIsAdmissible) {
  const Table manifest = ReadTable(kDatasets + "/silhouettes/manifest.csv");
  for (const auto& row : manifest.rows) {
    const std::string path = kDatasets + "/silhouettes/" + row.at("name") + ".csv";
    const sddt::Sketch sketch = sddt::ReadSketch(path);
    const sddt::AdmissibilityReport report = sddt::CheckAdmissibility(sketch.points);
    EXPECT_TRUE(report.admissible) << path << ": " << report.ToText();
    // sddt extract writes counter-clockwise outlines.
    EXPECT_EQ(report.orientation, "ccw") << path;
  }
  // And the program agrees on one of them.
  EXPECT_EQ(ValidateExitCode(kDatasets + "/silhouettes/star.csv"), 0);
}

TEST(DatasetTest, VariantVerdictsMatchValidate) {
  const Table manifest = ReadTable(kDatasets + "/variants/manifest.csv");
  ASSERT_GE(manifest.rows.size(), 5u);
  std::set<std::string> kinds;
  int negatives = 0;
  for (const auto& row : manifest.rows) {
    const std::string& name = row.at("name");
    SCOPED_TRACE(name);
    const std::string path = kDatasets + "/variants/" + name + ".csv";
    const std::vector<Point> points = ReadOutline(path);
    EXPECT_EQ(points.size(), std::stoul(row.at("points")));
    EXPECT_EQ(row.at("orientation"), SignedArea(points) > 0 ? "ccw" : "cw");
    const int expected = std::stoi(row.at("expected_exit"));
    EXPECT_EQ(row.at("expected"), expected == 0 ? "admissible" : "inadmissible");
    if (expected == 3) ++negatives;
    EXPECT_EQ(ValidateExitCode(path), expected);
    kinds.insert(row.at("kind"));
  }
  EXPECT_GE(negatives, 1);
  for (const char* kind : {"hand_noise", "unclosed", "uneven_spacing", "clockwise"}) {
    EXPECT_TRUE(kinds.count(kind)) << kind;
  }
}

cv::Mat Matrix(const json& j, int rows, int cols) {
  EXPECT_TRUE(j.is_array() && static_cast<int>(j.size()) == rows);
  cv::Mat m(rows, cols, CV_64F);
  for (int r = 0; r < rows; ++r) {
    EXPECT_EQ(static_cast<int>(j[r].size()), cols);
    for (int c = 0; c < cols; ++c) m.at<double>(r, c) = j[r][c].get<double>();
  }
  return m;
}

TEST(DatasetTest, ScenesAreWellFormedAndReprojectTheirGroundTruth) {
  const Table manifest = ReadTable(kDatasets + "/scenes/manifest.csv");
  ASSERT_GE(manifest.rows.size(), 3u);
  bool any_distortion = false;
  for (const auto& row : manifest.rows) {
    const std::string& name = row.at("scene");
    SCOPED_TRACE(name);
    const json scene = json::parse(ReadText(kDatasets + "/scenes/" + name + ".json"));
    const json truth = json::parse(ReadText(kDatasets + "/scenes/" + row.at("truth")));
    for (const char* field : {"camera", "plane", "pixels", "depth_z", "range"}) {
      ASSERT_TRUE(scene.contains(field)) << field;
    }
    const json& camera = scene["camera"];
    for (const char* field : {"width", "height", "K", "dist", "T_world_camera"}) {
      ASSERT_TRUE(camera.contains(field)) << field;
    }
    ASSERT_TRUE(scene["plane"].contains("point") && scene["plane"].contains("normal"));
    const int width = camera["width"].get<int>();
    const int height = camera["height"].get<int>();
    EXPECT_EQ(width, std::stoi(row.at("width")));
    EXPECT_EQ(height, std::stoi(row.at("height")));
    const cv::Mat K = Matrix(camera["K"], 3, 3);
    const cv::Mat T = Matrix(camera["T_world_camera"], 4, 4);
    std::vector<double> dist = camera["dist"].get<std::vector<double>>();
    ASSERT_EQ(dist.size(), 5u);
    const bool distorted = std::any_of(dist.begin(), dist.end(), [](double d) { return d != 0; });
    EXPECT_EQ(row.at("distortion"), distorted ? "yes" : "no");
    any_distortion = any_distortion || distorted;

    const json& pixels = scene["pixels"];
    const json& world = truth["world_points"];
    const json& surface = truth["surface_points"];
    const size_t n = pixels.size();
    EXPECT_EQ(n, std::stoul(row.at("points")));
    ASSERT_EQ(world.size(), n);
    ASSERT_EQ(surface.size(), n);
    ASSERT_EQ(scene["depth_z"].size(), n);
    ASSERT_EQ(scene["range"].size(), n);

    // OpenCV's own projection of the ground-truth world points gives the scene's pixels.
    const cv::Mat R_WC = T(cv::Rect(0, 0, 3, 3));
    const cv::Mat p_WC = T(cv::Rect(3, 0, 1, 3));
    const cv::Mat R_CW = R_WC.t();
    const cv::Mat t_CW = -R_CW * p_WC;
    cv::Mat rvec;
    cv::Rodrigues(R_CW, rvec);
    std::vector<cv::Point3d> p_W;
    for (const json& p : world)
      p_W.emplace_back(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    std::vector<cv::Point2d> projected;
    cv::projectPoints(p_W, rvec, t_CW, K, dist, projected);
    // The plane frame maps the surface points onto the world points.
    const cv::Mat X_WP = Matrix(truth["T_world_plane"], 4, 4);
    const cv::Vec3d normal(scene["plane"]["normal"][0].get<double>(),
                           scene["plane"]["normal"][1].get<double>(),
                           scene["plane"]["normal"][2].get<double>());
    const cv::Vec3d origin(scene["plane"]["point"][0].get<double>(),
                           scene["plane"]["point"][1].get<double>(),
                           scene["plane"]["point"][2].get<double>());
    double worst_px = 0, worst_plane = 0, worst_frame = 0, worst_depth = 0;
    for (size_t i = 0; i < n; ++i) {
      const double u = pixels[i][0].get<double>();
      const double v = pixels[i][1].get<double>();
      EXPECT_TRUE(u >= -0.5 && u <= width - 0.5 && v >= -0.5 && v <= height - 0.5) << i;
      worst_px = std::max(worst_px, std::hypot(projected[i].x - u, projected[i].y - v));
      const cv::Vec3d w(p_W[i].x, p_W[i].y, p_W[i].z);
      worst_plane = std::max(worst_plane, std::abs((w - origin).dot(normal)));
      const double a = surface[i][0].get<double>();
      const double b = surface[i][1].get<double>();
      for (int k = 0; k < 3; ++k) {
        const double mapped =
            X_WP.at<double>(k, 0) * a + X_WP.at<double>(k, 2) * b + X_WP.at<double>(k, 3);
        worst_frame = std::max(worst_frame, std::abs(mapped - w[k]));
      }
      const cv::Mat d = R_CW * (cv::Mat(w) - p_WC);
      worst_depth =
          std::max(worst_depth, std::abs(d.at<double>(2) - scene["depth_z"][i].get<double>()));
      worst_depth = std::max(worst_depth, std::abs(cv::norm(d) - scene["range"][i].get<double>()));
    }
    EXPECT_LT(worst_px, 1e-7);
    EXPECT_LT(worst_plane, 1e-12);
    EXPECT_LT(worst_frame, 1e-12);
    EXPECT_LT(worst_depth, 1e-12);
    // The outline is the physical size the manifest says.
    double a0 = 1e300, a1 = -1e300, b0 = 1e300, b1 = -1e300;
    for (const json& p : surface) {
      a0 = std::min(a0, p[0].get<double>());
      a1 = std::max(a1, p[0].get<double>());
      b0 = std::min(b0, p[1].get<double>());
      b1 = std::max(b1, p[1].get<double>());
    }
    EXPECT_NEAR(std::max(a1 - a0, b1 - b0), std::stod(row.at("size_m")), 0.01);
  }
  EXPECT_TRUE(any_distortion) << "one scene should exercise lens distortion";
}

// The projector recovers the ground-truth world points from every scene in every depth mode.
TEST(DatasetTest, ScenesProjectBackOntoTheirGroundTruth) {
  const Table manifest = ReadTable(kDatasets + "/scenes/manifest.csv");
  for (const auto& row : manifest.rows) {
    const std::string& name = row.at("scene");
    const sddt::Scene scene = sddt::ReadScene(kDatasets + "/scenes/" + name + ".json");
    const json truth = json::parse(ReadText(kDatasets + "/scenes/" + row.at("truth")));
    for (const sddt::DepthMode mode :
         {sddt::DepthMode::kPlane, sddt::DepthMode::kZ, sddt::DepthMode::kRange}) {
      SCOPED_TRACE(name + " " + sddt::DepthModeName(mode));
      const sddt::Projection projection = sddt::ProjectPixels(scene, mode);
      ASSERT_EQ(projection.p_W.cols(), static_cast<Eigen::Index>(truth["world_points"].size()));
      double worst = 0;
      for (Eigen::Index i = 0; i < projection.p_W.cols(); ++i) {
        for (int k = 0; k < 3; ++k) {
          worst = std::max(
              worst, std::abs(projection.p_W(k, i) - truth["world_points"][i][k].get<double>()));
        }
      }
      EXPECT_LT(worst, 1e-8) << "metres";
      // The recovered sketch is the truth's outline up to a rigid motion in the plane: same
      // area and perimeter.
      const Eigen::Matrix2Xd& ab = projection.surface_points;
      Eigen::Matrix2Xd truth_ab(2, ab.cols());
      for (Eigen::Index i = 0; i < ab.cols(); ++i) {
        truth_ab(0, i) = truth["surface_points"][i][0].get<double>();
        truth_ab(1, i) = truth["surface_points"][i][1].get<double>();
      }
      EXPECT_NEAR(sddt::SignedArea(ab), sddt::SignedArea(truth_ab), 1e-9);
      EXPECT_NEAR(sddt::Perimeter(ab), sddt::Perimeter(truth_ab), 1e-8);
    }
  }
}

}  // namespace
