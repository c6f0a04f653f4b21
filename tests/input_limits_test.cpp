// Hostile inputs at the geometry's edges: coordinates whose squares overflow or underflow (the
// sketch range, checked once by CheckAdmissibility, so validate and fit agree), unbounded files
// (/dev/zero, FIFOs, directories), deeply nested camera files, and images that are not images.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>
#include <thread>

#include "sddt/admissibility.hpp"
#include "sddt/camera.hpp"
#include "sddt/error.hpp"
#include "sddt/input_file.hpp"
#include "sddt/polyline_distance.hpp"
#include "sddt/projector.hpp"
#include "sddt/silhouette.hpp"
#include "sddt/sketch.hpp"
#include "testing/cli.hpp"
#include "testing/shapes.hpp"
#include "testing/temp_dir.hpp"

namespace sddt {
namespace {

using testing::Circle;
using testing::CliTest;
using testing::TempDir;
using testing::WriteText;

std::string Joined(const std::vector<std::string>& lines) {
  std::string all;
  for (const auto& l : lines) all += l + "\n";
  return all;
}

bool HasNonFiniteText(const std::string& s) {
  return s.find("nan") != std::string::npos || s.find("inf") != std::string::npos ||
         s.find("null") != std::string::npos;
}

std::string CircleCsv(double radius, const Eigen::Vector2d& centre = Eigen::Vector2d::Zero()) {
  const Eigen::Matrix2Xd c = Circle(radius, 64, 0.0, centre);
  std::string text = "x,y\n";
  char row[80];
  for (Eigen::Index i = 0; i < c.cols(); ++i) {
    std::snprintf(row, sizeof row, "%.17g,%.17g\n", c(0, i), c(1, i));
    text += row;
  }
  return text;
}

// ---- the sketch coordinate range --------------------------------------------------------------

TEST(SketchRange, HugeCirclesAreRefusedNamingThePointAndTheRange) {
  for (const double radius : {1e13, 1e150, 1e155, 1e200, 1e300}) {
    SCOPED_TRACE(radius);
    const AdmissibilityReport r = CheckAdmissibility(Circle(radius, 64));
    EXPECT_FALSE(r.admissible);
    ASSERT_EQ(r.errors.size(), 1u) << Joined(r.errors);
    EXPECT_NE(r.errors[0].find("point 0 ("), std::string::npos) << r.errors[0];
    EXPECT_NE(r.errors[0].find("outside the coordinate range |x|, |y| <= 1e+12"), std::string::npos)
        << r.errors[0];
    // Before: "all points are collinear" and nan in the report at 1e155.
    EXPECT_EQ(r.errors[0].find("collinear"), std::string::npos);
    EXPECT_FALSE(HasNonFiniteText(r.ToText())) << r.ToText();
    EXPECT_FALSE(HasNonFiniteText(r.ToJson())) << r.ToJson();
    EXPECT_THROW(SurfaceSketch::Prepare(Circle(radius, 64)), InadmissibleSketch);
  }
}

TEST(SketchRange, TinyAndFarOffsetSketchesAreDegenerate) {
  // Squared lengths underflow: before, "spans 0" or a zero perimeter.
  for (const double radius : {1e-13, 1e-200, 1e-300}) {
    SCOPED_TRACE(radius);
    const AdmissibilityReport r = CheckAdmissibility(Circle(radius, 64));
    EXPECT_FALSE(r.admissible);
    EXPECT_NE(Joined(r.errors).find("less than 1e-12"), std::string::npos) << Joined(r.errors);
    EXPECT_FALSE(HasNonFiniteText(r.ToText())) << r.ToText();
  }
  // A unit circle at 1e11 keeps only ~5 digits of its shape once centred.
  const AdmissibilityReport far = CheckAdmissibility(Circle(1.0, 64, 0.0, {1e11, 0}));
  EXPECT_FALSE(far.admissible);
  EXPECT_NE(Joined(far.errors).find("1e-10 of its largest coordinate 1e+11"), std::string::npos)
      << Joined(far.errors);
}

TEST(SketchRange, TheRangeEdgesAreAdmissibleAndTheirNormalisationFitsAModel) {
  for (const double radius : {1e-11, 1.0, 0.99e12}) {
    SCOPED_TRACE(radius);
    const SurfaceSketch s = SurfaceSketch::Prepare(Circle(radius, 64));
    const double scale = NormaliseSketch(s.points()).scale;
    EXPECT_GE(scale, kMinSketchScale);
    EXPECT_LE(scale, kMaxSketchScale);
  }
  EXPECT_TRUE(CheckAdmissibility(Circle(1e3, 64, 0.0, {1e11, -1e11})).admissible);
  // Every coordinate in range, but the mean radius of this square is beyond what a model holds.
  Eigen::Matrix2Xd square(2, 8);
  square << -1e12, 0, 1e12, 1e12, 1e12, 0, -1e12, -1e12,  //
      -1e12, -1e12, -1e12, 0, 1e12, 1e12, 1e12, 0;
  const AdmissibilityReport r = CheckAdmissibility(square);
  EXPECT_FALSE(r.admissible);
  EXPECT_NE(Joined(r.errors).find("the range a model holds"), std::string::npos)
      << Joined(r.errors);
}

TEST(SketchRange, DistanceStructuresRefuseOverflowingPointsAndAnswerQueriesWithInfinity) {
  const Eigen::Matrix2Xd huge = Circle(1e200, 16);
  EXPECT_THROW(PolylineDistance{huge}, InputError);
  EXPECT_THROW(PointSetNearest{huge}, InputError);
  EXPECT_THROW(HausdorffPolylines(huge, Circle(1.0, 16), 1e-6), InputError);
  EXPECT_THROW(HausdorffPointsToPolyline(huge, Circle(1.0, 16)), InputError);
  try {
    PolylineDistance{huge};
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("point 0 (1e+200, 0)"), std::string::npos) << e.what();
  }
  // A query beyond the range never reaches CGAL (which loops or traps there).
  const PolylineDistance to_circle(Circle(1.0, 16));
  const PointSetNearest nearest(Circle(1.0, 16));
  for (const Eigen::Vector2d& q : {Eigen::Vector2d(1e200, 0), Eigen::Vector2d(0, -1e300),
                                   Eigen::Vector2d(std::numeric_limits<double>::quiet_NaN(), 0)}) {
    EXPECT_EQ(to_circle.Distance(q), std::numeric_limits<double>::infinity());
    EXPECT_EQ(nearest.Distance(q), std::numeric_limits<double>::infinity());
    Eigen::VectorXd d;
    Eigen::Matrix2Xd gradient;
    to_circle.Query(q, &d, nullptr, &gradient);
    EXPECT_TRUE(gradient.isZero());
  }
  EXPECT_NEAR(to_circle.Distance(Eigen::Vector2d(1e99, 0)), 1e99, 1e85);
}

TEST(SketchRange, ProjectedPointsBeyondTheRangeAreRefusedNamingThePixel) {
  // A plane 1e13 in front of the camera: the surface frame's origin could not be stored in a model.
  const std::string scene =
      R"({"camera": {"width": 640, "height": 480, "K": [[500, 0, 320], [0, 500, 240], [0, 0, 1]],
          "T_world_camera": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]},
          "plane": {"point": [0, 0, 1e13], "normal": [0, 0, 1]},
          "pixels": [[320, 240], [330, 240], [320, 250]]})";
  try {
    ProjectPixels(ReadSceneText(scene, "far.json"), DepthMode::kPlane);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pixel 0"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("is outside the coordinate range |x|, |y|, |z| <= 1e+12"),
              std::string::npos)
        << e.what();
  }
}

class SketchRangeCli : public CliTest {};

TEST_F(SketchRangeCli, ValidateAndFitAgreeAcrossTheRange) {
  for (const double radius : {1e150, 1e155, 1e13, 1e-300}) {
    SCOPED_TRACE(radius);
    WriteText(Path("c.csv"), CircleCsv(radius));
    const auto validate = Run("validate " + Path("c.csv"));
    const auto fit = Run("fit " + Path("c.csv") + " -q --max-time 2 -o " + Path("m.json"));
    EXPECT_EQ(validate.code, 3) << validate.out << validate.err;
    EXPECT_EQ(fit.code, 3) << fit.out << fit.err;
    EXPECT_FALSE(HasNonFiniteText(validate.out)) << validate.out;
    EXPECT_FALSE(std::filesystem::exists(Path("m.json")));
  }
}

// ---- bounded reads ----------------------------------------------------------------------------

TEST(InputFile, DirectoriesMissingFilesAndDevicesAreNamed) {
  TempDir dir("sddt_input_file");
  auto error = [](const std::string& path, InputFileKind kind) {
    try {
      ReadInputFile(path, kind);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::filesystem::create_directories(dir.File("d"));
  EXPECT_EQ(error(dir.File("d"), InputFileKind::kSketch),
            dir.File("d") + ": is a directory, not a sketch file");
  EXPECT_EQ(error(dir.File("d"), InputFileKind::kImage),
            dir.File("d") + ": is a directory, not an image file");
  EXPECT_EQ(error(dir.File("none.csv"), InputFileKind::kSketch),
            dir.File("none.csv") + ": cannot open: no such sketch file");
  // A character device without an end is read to the limit, then refused (a camera file: 16 MiB).
  EXPECT_EQ(error("/dev/zero", InputFileKind::kCamera),
            "/dev/zero: more than 16 MiB read from a character device, the limit for a camera "
            "file");
  EXPECT_THROW(ReadCameraFile("/dev/zero"), InputError);
  EXPECT_THROW(ReadSketch(dir.File("d")), InputError);
  // A regular file over the limit is refused before it is read.
  {
    std::ofstream big(dir.File("big.yaml"));
    big.seekp((std::streamoff{16} << 20) + 1);
    big << 'x';
  }
  EXPECT_NE(error(dir.File("big.yaml"), InputFileKind::kCamera)
                .find("more than the 16 MiB a camera file may have"),
            std::string::npos);
}

TEST(InputFile, AFifoIsReadOnceWithTheBound) {
  TempDir dir("sddt_input_fifo");
  const std::string fifo = dir.File("sketch.fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string text = CircleCsv(1.0);
  std::thread writer([&] { std::ofstream(fifo) << text; });
  const Sketch sketch = ReadSketch(fifo);
  writer.join();
  EXPECT_EQ(sketch.points.cols(), 64);
}

TEST(InputFile, SketchStreamsAreBoundedToo) {
  // An endless stream (an istream over /dev/zero) ends at the sketch limit.
  std::ifstream zero("/dev/zero", std::ios::binary);
  try {
    ReadSketchCsv(zero, "zero");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "zero: more than 256 MiB read, the limit for a sketch file");
  }
}

TEST_F(SketchRangeCli, ValidateRefusesDevZeroAndDirectoriesAndReadsPipes) {
  const auto zero = Run("validate /dev/zero");
  EXPECT_EQ(zero.code, 1);
  EXPECT_NE(zero.err.find("/dev/zero: more than 256 MiB read from a character device"),
            std::string::npos)
      << zero.err;
  std::filesystem::create_directories(Path("dir"));
  const auto directory = Run("validate " + Path("dir"));
  EXPECT_EQ(directory.code, 1);
  EXPECT_NE(directory.err.find("is a directory, not a sketch file"), std::string::npos)
      << directory.err;
  WriteText(Path("c.csv"), CircleCsv(1.0));
  const auto piped = Run("validate /dev/stdin < " + Path("c.csv"));
  EXPECT_EQ(piped.code, 0) << piped.err;
}

// ---- nesting ----------------------------------------------------------------------------------

std::string CameraError(const std::string& text, const std::string& name) {
  try {
    ReadCameraText(text, name);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(CameraNesting, DeepNestingIsRefusedBeforeTheParsers) {
  const int deep = 100000;  // overflowed the stack in cv::FileStorage and rapidxml
  const std::string open(deep, '['), close(deep, ']');
  std::string dashes;
  for (int i = 0; i < deep; ++i) dashes += "- ";
  std::string xml = "<?xml version=\"1.0\"?>\n<opencv_storage>\n";
  for (int i = 0; i < deep; ++i) xml += "<a>";
  for (int i = 0; i < deep; ++i) xml += "</a>";
  xml += "</opencv_storage>\n";
  std::string blocks = "%YAML:1.0\n";
  for (int i = 0; i < 200; ++i) blocks += std::string(i, ' ') + "k" + std::to_string(i) + ":\n";
  const struct {
    std::string name, text;
  } cases[] = {
      {"flow.yaml", "%YAML:1.0\nK: " + open + close + "\n"},
      {"ros.yaml", "image_width: 640\nK: {a: " + open + close + "}\n"},
      {"dashes.yaml", "%YAML:1.0\n" + dashes + "1\n"},
      {"blocks.yaml", blocks + std::string(200, ' ') + "v: 1\n"},
      {"deep.xml", xml},
      {"deep.json", "{\"camera\": " + open + close + "}"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string message = CameraError(c.text, c.name);
    EXPECT_NE(message.find(c.name + ": line "), std::string::npos) << message;
    EXPECT_NE(message.find("nested deeper than 100 levels"), std::string::npos) << message;
  }
  // Brackets inside strings and comments, and an apostrophe in a plain scalar, open nothing.
  const std::string quoted =
      "%YAML:1.0\nname: \"" + open + "\"\n# " + open + "\nowner: O'Brien [\nimage_width: 640\n";
  EXPECT_EQ(CameraError(quoted, "q.yaml").find("nested deeper"), std::string::npos);
  const std::string json_string = "{\"note\": \"" + open + "\", \"width\": 1}";
  EXPECT_EQ(CameraError(json_string, "s.json").find("nested deeper"), std::string::npos);
}

// ---- images -----------------------------------------------------------------------------------

TEST_F(SketchRangeCli, BadImagesGiveOneLineOfError) {
  WriteText(Path("text.png"), CircleCsv(1.0));
  // A PNG signature and the start of a header, then nothing.
  WriteText(Path("cut.png"),
            std::string("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR\0\0\0\x10\0\0\0\x10", 24));
  // A JPEG that stops after its start-of-scan marker: OpenCV would fill it with grey silently.
  WriteText(Path("cut.jpg"), std::string("\xff\xd8\xff\xc0\0\x11\x08\0\x10\0\x10\x03"
                                         "\x01\x22\0\x02\x11\x01\x03\x11\x01\xff\xda\0\x0c",
                                         25));
  // A GIF header of 16 x 16 pixels and garbage (FFmpeg's decoder logs "[gif @ 0x...]" lines).
  WriteText(Path("text.gif"), std::string("GIF89a\x10\0\x10\0 and nothing else", 27));
  for (const char* name : {"text.png", "cut.png", "cut.jpg", "text.gif"}) {
    SCOPED_TRACE(name);
    const auto r = Run("extract " + Path(name) + " -o " + Path("out.csv"));
    EXPECT_EQ(r.code, 1);
    // One line: ours. Before: OpenCV's "[ WARN:0@...]", libpng's, FFmpeg's or GStreamer's lines.
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(std::string(name) + ": cannot read the image"), std::string::npos)
        << r.err;
    EXPECT_FALSE(std::filesystem::exists(Path("out.csv")));
  }
  const auto r = Run("extract " + Path("text.png") + " -o " + Path("out.csv"));
  EXPECT_NE(r.err.find("not a format OpenCV reads"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("starts with \"x,y\\n"), std::string::npos) << r.err;
  // `fit` on an image that is not one says so too, in one line.
  const auto fit = Run("fit " + Path("cut.png") + " -q -o " + Path("m.json"));
  EXPECT_EQ(fit.code, 1);
  EXPECT_EQ(std::count(fit.err.begin(), fit.err.end(), '\n'), 1) << fit.err;
}

TEST(ImageLimits, AHeaderClaimingTooManyPixelsIsRefusedBeforeDecoding) {
  TempDir dir("sddt_image_limits");
  // A PNG header of 100000 x 100000 pixels (10 gigapixels) and nothing to decode.
  std::string png("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR\0\x01\x86\xa0\0\x01\x86\xa0\x08\x02\0\0\0", 29);
  png += std::string(4, '\0');
  WriteText(dir.File("bomb.png"), png);
  try {
    ExtractSilhouette(dir.File("bomb.png"));
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the PNG image has 10000 megapixels, more than the 268 "
                                         "megapixels an image may have"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace sddt
