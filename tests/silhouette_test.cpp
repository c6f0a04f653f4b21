// Silhouette extraction: shapes drawn with OpenCV into PNGs are recovered to pixel accuracy, not
// mirrored, ccw; holes are reported; blank and ambiguous images are refused.
#include "sddt/silhouette.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sddt/error.hpp"
#include "sddt/polyline_distance.hpp"
#include "sddt/sketch.hpp"

namespace sddt {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kWidth = 320, kHeight = 240;

class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ =
        std::filesystem::temp_directory_path() /
        ("sddt_silhouette_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

cv::Mat White() { return cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar(255, 255, 255)); }

// The ellipse cv::ellipse(centre, axes, angle) rasterises, in sketch coordinates (x = column,
// y = height - 1 - row): parametrised in image coordinates (row down), then flipped.
Eigen::Matrix2Xd AnalyticEllipse(cv::Point2d centre, double a, double b, double angle_degrees) {
  const int n = 2000;
  Eigen::Matrix2Xd p(2, n);
  const double angle = angle_degrees * kPi / 180.0;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * kPi * i / n;
    // Image coordinates (row down), as OpenCV rasterises it.
    const double x =
        centre.x + a * std::cos(t) * std::cos(angle) - b * std::sin(t) * std::sin(angle);
    const double y =
        centre.y + a * std::cos(t) * std::sin(angle) + b * std::sin(t) * std::cos(angle);
    p.col(i) << x, kHeight - 1.0 - y;
  }
  return p;
}

Eigen::Matrix2Xd Flip(const std::vector<cv::Point>& image_points) {
  Eigen::Matrix2Xd p(2, static_cast<Eigen::Index>(image_points.size()));
  for (std::size_t i = 0; i < image_points.size(); ++i) {
    p.col(static_cast<Eigen::Index>(i)) << image_points[i].x, kHeight - 1.0 - image_points[i].y;
  }
  return p;
}

std::string ErrorOf(const std::string& path, const SilhouetteOptions& options = {}) {
  try {
    ExtractSilhouette(path, options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Silhouette, RotatedEllipseIsRecoveredNotMirroredAndCcw) {
  TempDir dir;
  cv::Mat image = White();
  const cv::Point2d centre(150, 110);
  const double a = 90, b = 50, angle = 30;
  cv::ellipse(image, cv::Point(150, 110), cv::Size(90, 50), angle, 0, 360, cv::Scalar(0, 0, 0),
              cv::FILLED, cv::LINE_8);
  ASSERT_TRUE(cv::imwrite(dir.File("ellipse.png"), image));
  for (double sigma : {0.0, 1.5}) {
    SCOPED_TRACE("sigma " + std::to_string(sigma));
    SilhouetteOptions options;
    options.smooth_sigma = sigma;
    const Outline outline = ExtractSilhouette(dir.File("ellipse.png"), options);
    EXPECT_EQ(outline.mask_source, "luminance");
    EXPECT_EQ(outline.holes, 0);
    EXPECT_EQ(outline.width, kWidth);
    EXPECT_GT(SignedArea(outline.points), 0);  // ccw
    const Eigen::Matrix2Xd truth = AnalyticEllipse(centre, a, b, angle);
    const HausdorffResult h = HausdorffPolylines(outline.points, truth, 1e-3);
    EXPECT_LT(h.value, 1.5);
    // A mirrored outline (the ellipse turned the other way) would be ~30 px off.
    const HausdorffResult mirrored =
        HausdorffPolylines(outline.points, AnalyticEllipse(centre, a, b, -angle), 1e-3);
    EXPECT_GT(mirrored.value, 20);
    // Pixel centres of the boundary lie up to half a pixel inside the drawn shape.
    const double perimeter = Perimeter(truth);
    EXPECT_NEAR(outline.area, kPi * a * b, 1.0 * perimeter);
    EXPECT_NEAR(outline.area, std::abs(SignedArea(outline.points)), 1e-9);
  }
}

TEST(Silhouette, PolygonOutlineAndCliOutputIsASketch) {
  TempDir dir;
  cv::Mat image = White();
  // An asymmetric triangle: its mirror image is far from it.
  const std::vector<cv::Point> triangle{{40, 200}, {280, 180}, {90, 30}};
  cv::fillPoly(image, std::vector<std::vector<cv::Point>>{triangle}, cv::Scalar(20, 20, 20));
  ASSERT_TRUE(cv::imwrite(dir.File("triangle.png"), image));
  const Outline outline = ExtractSilhouette(dir.File("triangle.png"));
  const Eigen::Matrix2Xd truth = Flip(triangle);
  EXPECT_LT(HausdorffPolylines(outline.points, truth, 1e-3).value, 1.5);
  EXPECT_NEAR(outline.area, std::abs(SignedArea(truth)), Perimeter(truth));
  EXPECT_GT(SignedArea(outline.points), 0);

  const std::string command = std::string(SDDT_CLI_PATH) + " extract " + dir.File("triangle.png") +
                              " -o " + dir.File("outline.csv") + " > " + dir.File("out.txt");
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const Sketch sketch = ReadSketch(dir.File("outline.csv"));
  EXPECT_EQ(sketch.points, outline.points);
}

TEST(Silhouette, HolesAreIgnoredAndReported) {
  TempDir dir;
  cv::Mat image = White();
  cv::ellipse(image, cv::Point(160, 120), cv::Size(100, 80), 0, 0, 360, cv::Scalar(0, 0, 0),
              cv::FILLED);
  cv::circle(image, cv::Point(130, 120), 20, cv::Scalar(255, 255, 255), cv::FILLED);
  cv::circle(image, cv::Point(200, 110), 12, cv::Scalar(255, 255, 255), cv::FILLED);
  ASSERT_TRUE(cv::imwrite(dir.File("holes.png"), image));
  const Outline outline = ExtractSilhouette(dir.File("holes.png"));
  EXPECT_EQ(outline.holes, 2);
  EXPECT_LT(HausdorffPolylines(outline.points, AnalyticEllipse({160, 120}, 100, 80, 0), 1e-3).value,
            1.5);
}

TEST(Silhouette, BlankAndAmbiguousImagesAreRefused) {
  TempDir dir;
  ASSERT_TRUE(cv::imwrite(dir.File("blank.png"), White()));
  EXPECT_NE(ErrorOf(dir.File("blank.png")).find("no shape"), std::string::npos);
  SilhouetteOptions fixed;
  fixed.threshold = 100;
  EXPECT_NE(ErrorOf(dir.File("blank.png"), fixed).find("no shape"), std::string::npos);

  cv::Mat two = White();
  cv::circle(two, cv::Point(80, 120), 50, cv::Scalar(0, 0, 0), cv::FILLED);
  cv::circle(two, cv::Point(230, 120), 45, cv::Scalar(0, 0, 0), cv::FILLED);
  ASSERT_TRUE(cv::imwrite(dir.File("two.png"), two));
  const std::string message = ErrorOf(dir.File("two.png"));
  EXPECT_NE(message.find("2 shapes of comparable size"), std::string::npos) << message;
  EXPECT_NE(message.find("--largest"), std::string::npos) << message;
  SilhouetteOptions largest;
  largest.accept_largest = true;
  const Outline outline = ExtractSilhouette(dir.File("two.png"), largest);
  EXPECT_LT(outline.points.row(0).maxCoeff(), 140);  // the left, larger circle
  ASSERT_EQ(outline.shape_areas.size(), 2u);
  EXPECT_GT(outline.shape_areas[0], outline.shape_areas[1]);

  // A light shape on dark ground reads as "everything is shape" until inverted.
  cv::Mat dark(kHeight, kWidth, CV_8UC1, cv::Scalar(0));
  cv::circle(dark, cv::Point(160, 120), 60, cv::Scalar(255), cv::FILLED);
  ASSERT_TRUE(cv::imwrite(dir.File("dark.png"), dark));
  EXPECT_NE(ErrorOf(dir.File("dark.png")).find("--invert"), std::string::npos);
  SilhouetteOptions inverted;
  inverted.invert = true;
  EXPECT_NEAR(ExtractSilhouette(dir.File("dark.png"), inverted).area, kPi * 60 * 60, 2 * kPi * 60);

  EXPECT_NE(ErrorOf(dir.File("missing.png")).find("no such image file"), std::string::npos);
  std::ofstream(dir.File("junk.png")) << "not an image";
  EXPECT_NE(ErrorOf(dir.File("junk.png")).find("cannot read the image"), std::string::npos);

  const std::string command = std::string(SDDT_CLI_PATH) + " extract " + dir.File("blank.png") +
                              " -o " + dir.File("x.csv") + " 2> /dev/null";
  const int status = std::system(command.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1);
  EXPECT_FALSE(std::filesystem::exists(dir.File("x.csv")));
}

TEST(Silhouette, AlphaMaskIsUsedWhenItVaries) {
  TempDir dir;
  // White opaque shape on a transparent white ground: only the alpha channel tells them apart.
  cv::Mat image(kHeight, kWidth, CV_8UC4, cv::Scalar(255, 255, 255, 0));
  cv::circle(image, cv::Point(160, 120), 70, cv::Scalar(255, 255, 255, 255), cv::FILLED);
  ASSERT_TRUE(cv::imwrite(dir.File("alpha.png"), image));
  const Outline outline = ExtractSilhouette(dir.File("alpha.png"));
  EXPECT_EQ(outline.mask_source, "alpha");
  EXPECT_NEAR(outline.area, kPi * 70 * 70, 2 * kPi * 70);
  SilhouetteOptions alpha;
  alpha.use_alpha = true;
  ASSERT_TRUE(cv::imwrite(dir.File("rgb.png"), White()));
  EXPECT_NE(ErrorOf(dir.File("rgb.png"), alpha).find("no alpha channel"), std::string::npos);
}

TEST(Silhouette, ClosingJoinsAndOpeningRemovesSpurs) {
  TempDir dir;
  cv::Mat image = White();
  // Two halves separated by a 2-pixel crack, and a one-pixel spur to the right.
  cv::rectangle(image, cv::Point(60, 60), cv::Point(139, 180), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::rectangle(image, cv::Point(142, 60), cv::Point(220, 180), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::line(image, cv::Point(220, 120), cv::Point(300, 120), cv::Scalar(0, 0, 0), 1);
  ASSERT_TRUE(cv::imwrite(dir.File("crack.png"), image));
  EXPECT_NE(ErrorOf(dir.File("crack.png")).find("comparable"), std::string::npos);
  SilhouetteOptions options;
  options.close_radius = 2;
  const Outline closed = ExtractSilhouette(dir.File("crack.png"), options);
  EXPECT_NEAR(closed.area, 160.0 * 120.0, 400.0);
  EXPECT_GT(closed.points.row(0).maxCoeff(), 290);  // the spur is still there
  options.open_radius = 1;
  const Outline opened = ExtractSilhouette(dir.File("crack.png"), options);
  EXPECT_LT(opened.points.row(0).maxCoeff(), 230);  // a bump at the junction may remain
  EXPECT_NEAR(opened.area, 160.0 * 120.0, 400.0);
}

// A GIF frame (OpenCV 4.6's imread cannot decode GIF; the reader falls back to cv::VideoCapture).
// The file is written by hand: a 2-colour GIF whose LZW stream restarts (clear code) every two
// pixels, so every code stays 3 bits wide.
TEST(Silhouette, ReadsTheFirstFrameOfAGif) {
  TempDir dir;
  const int w = 64, h = 48;
  std::vector<int> codes;
  for (int i = 0; i < w * h; i += 2) {
    codes.push_back(4);  // clear
    for (int k = i; k < i + 2; ++k) {
      const double x = (k % w - 30) / 20.0, y = (k / w - 24) / 14.0;
      codes.push_back(x * x + y * y <= 1 ? 1 : 0);  // colour 1 is black
    }
  }
  codes.push_back(5);  // end
  std::string lzw;
  unsigned bits = 0, count = 0;
  for (int code : codes) {
    bits |= static_cast<unsigned>(code) << count;
    count += 3;
    for (; count >= 8; count -= 8, bits >>= 8) lzw.push_back(static_cast<char>(bits & 255));
  }
  if (count > 0) lzw.push_back(static_cast<char>(bits & 255));
  std::string gif = "GIF89a";
  const std::vector<int> header{w & 255, w >> 8, h & 255, h >> 8, 0x80, 0, 0,  // screen
                                255, 255, 255, 0, 0, 0,                        // palette
                                0x2c, 0, 0, 0, 0, w & 255, w >> 8, h & 255, h >> 8, 0,  // image
                                2};  // LZW minimum code size
  for (int v : header) {
    gif.push_back(static_cast<char>(v));
  }
  for (std::size_t i = 0; i < lzw.size(); i += 255) {
    const std::string block = lzw.substr(i, 255);
    gif.push_back(static_cast<char>(block.size()));
    gif += block;
  }
  gif += std::string("\0;", 2);
  std::ofstream(dir.File("ellipse.gif"), std::ios::binary) << gif;
  const Outline outline = ExtractSilhouette(dir.File("ellipse.gif"));
  EXPECT_EQ(outline.width, w);
  EXPECT_EQ(outline.height, h);
  EXPECT_NEAR(outline.area, kPi * 20 * 14, 2 * kPi * 17);
}

}  // namespace
}  // namespace sddt
