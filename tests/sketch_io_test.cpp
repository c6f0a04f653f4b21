// Sketch reading/writing and preparation (resampling, smoothing, normalisation).
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "sddt/constants.hpp"
#include "sddt/error.hpp"
#include "sddt/sketch.hpp"
#include "testing/shapes.hpp"

namespace sddt {
namespace {


Sketch Csv(const std::string& text) {
  std::istringstream in(text);
  return ReadSketchCsv(in, "pts.csv");
}
Sketch Json(const std::string& text) {
  std::istringstream in(text);
  return ReadSketchJson(in, "pts.json");
}

// The reader's message for `text`, which must be rejected.
template <typename Reader>
std::string ErrorOf(Reader reader, const std::string& text) {
  try {
    reader(text);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted: " << text;
  return "";
}

std::filesystem::path TempDir() {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("sddt_sketch_io_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

double SegmentDistance(const Eigen::Vector2d& q, const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b) {
  const double t = std::clamp((q - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return (q - (a + t * (b - a))).norm();
}
double BruteDistance(const Eigen::Vector2d& q, const Eigen::Matrix2Xd& closed) {
  double best = INFINITY;
  for (Eigen::Index i = 0; i < closed.cols(); ++i) {
    best = std::min(best, SegmentDistance(q, closed.col(i), closed.col((i + 1) % closed.cols())));
  }
  return best;
}

TEST(SketchCsv, ReadsHeaderCommentsBlankLinesAndSeparators) {
  const Sketch s =
      Csv("\xEF\xBB\xBF# drawn on the wall\r\nx,y\r\n\n1, 2\r\n-3.5e-2,4 # tip\n5 6\n+7,8\n");
  ASSERT_EQ(s.points.cols(), 4);
  EXPECT_EQ(s.points.col(0), Eigen::Vector2d(1, 2));
  EXPECT_EQ(s.points.col(1), Eigen::Vector2d(-3.5e-2, 4));
  EXPECT_EQ(s.points.col(2), Eigen::Vector2d(5, 6));
  EXPECT_EQ(s.points.col(3), Eigen::Vector2d(7, 8));
  EXPECT_EQ(s.lines, (std::vector<int>{4, 5, 6, 7}));
  EXPECT_EQ(s.source, "pts.csv");
  EXPECT_TRUE(s.notes.empty());
}

TEST(SketchCsv, RemovesOnlyExactConsecutiveDuplicatesAndReportsTheirLines) {
  const Sketch s = Csv("x,y\n0,0\n0,0\n1,0\n1,0\n1,0\n1,1\n0,0\n");
  ASSERT_EQ(s.points.cols(), 4);  // the final (0,0) is not consecutive to the first: kept
  EXPECT_EQ(s.lines, (std::vector<int>{2, 4, 7, 8}));
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_NE(s.notes[0].find("removed 3"), std::string::npos) << s.notes[0];
  EXPECT_NE(s.notes[0].find("lines 3, 5, 6"), std::string::npos) << s.notes[0];
  // Nearly equal is not equal.
  EXPECT_EQ(Csv("0,0\n0,1e-300\n").points.cols(), 2);
}

TEST(SketchCsv, EveryErrorNamesFileAndLine) {
  auto csv = [](const std::string& t) { return Csv(t); };
  EXPECT_NE(ErrorOf(csv, "").find("pts.csv:1: empty file"), std::string::npos);
  EXPECT_NE(ErrorOf(csv, "# only\n\n").find("pts.csv:2: no points"), std::string::npos);
  EXPECT_NE(ErrorOf(csv, "x,y\n").find("pts.csv:1: no points"), std::string::npos);
  const std::string bad = ErrorOf(csv, "x,y\n1,2\n3,abc\n");
  EXPECT_NE(bad.find("pts.csv:3:"), std::string::npos) << bad;
  EXPECT_NE(bad.find("'abc' is not a number"), std::string::npos) << bad;
  EXPECT_NE(ErrorOf(csv, "1,2\n3,4\nnan,1\n").find("pts.csv:3: column x"), std::string::npos);
  EXPECT_NE(ErrorOf(csv, "1,2\n3,-inf\n").find("pts.csv:2: column y"), std::string::npos);
  EXPECT_NE(ErrorOf(csv, "1,2\n3,-inf\n").find("not finite"), std::string::npos);
  EXPECT_NE(ErrorOf(csv, "1,2\n1e999,0\n").find("pts.csv:2: column x"), std::string::npos);
  const std::string one = ErrorOf(csv, "1,2\n\n7\n");
  EXPECT_NE(one.find("pts.csv:3: expected 2 columns x,y, found 1"), std::string::npos) << one;
  EXPECT_NE(ErrorOf(csv, "1,2,3\n").find("pts.csv:1: expected 2 columns x,y, found 3"),
            std::string::npos);
  EXPECT_NE(ErrorOf(csv, "1,\n").find("pts.csv:1: column y"), std::string::npos);
  // A second header-like line is data, and wrong.
  EXPECT_NE(ErrorOf(csv, "x,y\n1,2\nx,y\n").find("pts.csv:3:"), std::string::npos);
  EXPECT_NE(ErrorOf(csv, "1;2\n").find("pts.csv:1:"), std::string::npos);
}

TEST(SketchJson, ReadsObjectBareArrayAndIgnoresOtherKeys) {
  const Sketch s = Json(
      "{\"name\": {\"nested\": [1, [2, 3]], \"s\": \"x\"},\n \"points\": [[0, 0],\n [1.5, -2],\n"
      "   [3, 4e2]], \"units\": null}");
  ASSERT_EQ(s.points.cols(), 3);
  EXPECT_EQ(s.points.col(1), Eigen::Vector2d(1.5, -2));
  EXPECT_EQ(s.points.col(2), Eigen::Vector2d(3, 400));
  EXPECT_EQ(s.lines, (std::vector<int>{2, 3, 4}));
  const Sketch bare = Json("[[1,2],[1,2],[3,4]]");
  EXPECT_EQ(bare.points.cols(), 2);
  EXPECT_EQ(bare.notes.size(), 1u);
}

TEST(SketchJson, EveryErrorNamesFileAndLine) {
  auto json = [](const std::string& t) { return Json(t); };
  EXPECT_NE(ErrorOf(json, "  \n").find("pts.json:1: empty file"), std::string::npos);
  EXPECT_NE(ErrorOf(json, "{\"pts\": []}").find("pts.json:1:"), std::string::npos);
  EXPECT_NE(ErrorOf(json, "{\"points\": []}").find("empty"), std::string::npos);
  const std::string one = ErrorOf(json, "{\"points\": [\n[0, 0],\n[1],\n[2, 2]]}");
  EXPECT_NE(one.find("pts.json:3: point 1: expected [x, y], found 1 number"), std::string::npos)
      << one;
  const std::string str = ErrorOf(json, "{\"points\": [[0, 0],\n [\"a\", 1]]}");
  EXPECT_NE(str.find("pts.json:2: point 1: expected a number, found a string"), std::string::npos)
      << str;
  const std::string nan = ErrorOf(json, "{\"points\": [[0, 0],\n\n [NaN, 1]]}");
  EXPECT_NE(nan.find("pts.json:3: invalid JSON"), std::string::npos) << nan;
  EXPECT_NE(nan.find("NaN and Inf"), std::string::npos) << nan;
  const std::string big = ErrorOf(json, "{\"points\": [[0, 0],\n [1e999, 1]]}");
  EXPECT_NE(big.find("pts.json:2:"), std::string::npos) << big;
  EXPECT_NE(big.find("overflow"), std::string::npos) << big;
  EXPECT_EQ(big.find("json.exception"), std::string::npos) << big;
  const std::string inf = ErrorOf(json, "[[0, 0],\n [1, -Infinity]]");
  EXPECT_NE(inf.find("pts.json:2: invalid JSON"), std::string::npos) << inf;
  EXPECT_NE(inf.find("NaN and Inf"), std::string::npos) << inf;
  EXPECT_NE(ErrorOf(json, "{\"points\": [[0, 0]\n\n [1, 1]]}").find("pts.json:3: invalid JSON"),
            std::string::npos);
  EXPECT_NE(ErrorOf(json, "{\"points\": 5}").find("must be an array"), std::string::npos);
  EXPECT_NE(ErrorOf(json, "{\"points\": {\"a\": 1}}").find("must be an array"), std::string::npos);
  EXPECT_NE(ErrorOf(json, "[[[1, 2], 3]]").find("nested array"), std::string::npos);
  EXPECT_NE(ErrorOf(json, "[1, 2]").find("point 0: expected [x, y]"), std::string::npos);
  EXPECT_NE(ErrorOf(json, "{\"points\": [[0,0]], \"points\": [[1,1]]}").find("duplicate"),
            std::string::npos);
}

TEST(SketchFile, WriteReadRoundTripIsExactAndFormatIsSniffed) {
  const auto dir = TempDir();
  Eigen::Matrix2Xd p(2, 4);
  p << 1.0 / 3.0, -1e-300, 1e300, 123456789.123456789,  //
      std::nextafter(1.0, 2.0), 0.1, -2.5e-8, 7;
  const std::string csv = (dir / "round.csv").string();
  WriteSketchCsv(p, csv);
  const Sketch s = ReadSketch(csv);
  ASSERT_EQ(s.points.cols(), 4);
  EXPECT_EQ(s.points, p);  // bit-exact with %.17g
  EXPECT_EQ(s.source, csv);
  // No temporary file left behind.
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    files += entry.is_regular_file();
  EXPECT_EQ(files, 1);

  const std::string json = (dir / "sketch.txt").string();
  std::ofstream(json) << "\n  {\"points\": [[1, 2], [3, 4]]}\n";
  EXPECT_EQ(ReadSketch(json).points.cols(), 2);

  try {
    ReadSketch((dir / "missing.csv").string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.csv: cannot open"), std::string::npos);
  }
  EXPECT_THROW(WriteSketchCsv(p, (dir / "no_such_dir" / "x.csv").string()), InputError);
  Eigen::Matrix2Xd bad = p;
  bad(0, 1) = NAN;
  EXPECT_THROW(WriteSketchCsv(bad, (dir / "bad.csv").string()), InputError);
  std::filesystem::remove_all(dir);
}

TEST(SketchPrep, PerimeterAreaOrientationCentroid) {
  Eigen::Matrix2Xd square(2, 4);
  square << 0, 2, 2, 0,  //
      0, 0, 2, 2;
  EXPECT_DOUBLE_EQ(Perimeter(square), 8.0);
  EXPECT_DOUBLE_EQ(SignedArea(square), 4.0);
  EXPECT_DOUBLE_EQ(SignedArea(testing::Reversed(square)), -4.0);
  EXPECT_EQ(Orientation(square), "ccw");
  EXPECT_EQ(Orientation(testing::Reversed(square)), "cw");
  EXPECT_TRUE(Centroid(square).isApprox(Eigen::Vector2d(1, 1), 1e-15));
  // Far from the origin the shoelace sum must not cancel.
  const Eigen::Matrix2Xd far = testing::Transformed(square, 1.0, Eigen::Vector2d(1e9, -3e9));
  EXPECT_NEAR(SignedArea(far), 4.0, 1e-6);
  const int n = 50;
  const Eigen::Matrix2Xd c = testing::Circle(3.0, n, 0.2, Eigen::Vector2d(-1, 5));
  EXPECT_NEAR(SignedArea(c), 0.5 * n * 9.0 * std::sin(2 * kPi / n), 1e-12);
  EXPECT_NEAR(Perimeter(c), 2.0 * n * 3.0 * std::sin(kPi / n), 1e-12);
  EXPECT_LT((Centroid(c) - Eigen::Vector2d(-1, 5)).norm(), 1e-13);
}

TEST(SketchPrep, ArcLengthParameter) {
  Eigen::Matrix2Xd rect(2, 4);
  rect << 0, 3, 3, 0,  //
      0, 0, 1, 1;
  const Eigen::VectorXd s = ArcLengthParameter(rect);
  ASSERT_EQ(s.size(), 4);
  EXPECT_DOUBLE_EQ(s(0), 0.0);
  EXPECT_DOUBLE_EQ(s(1), 3.0 / 8.0);
  EXPECT_DOUBLE_EQ(s(2), 4.0 / 8.0);
  EXPECT_DOUBLE_EQ(s(3), 7.0 / 8.0);
}

TEST(SketchPrep, ResamplingIsUniformAndOnTheCurve) {
  // On a polygon whose corners fall on samples, every chord is exactly the spacing.
  Eigen::Matrix2Xd rect(2, 4);
  rect << 0, 3, 3, 0,  //
      0, 0, 1, 1;
  const Eigen::Matrix2Xd r = ResampleByArcLength(rect, 80);
  ASSERT_EQ(r.cols(), 80);
  EXPECT_EQ(r.col(0), rect.col(0));
  for (int i = 0; i < 80; ++i) {
    EXPECT_NEAR((r.col((i + 1) % 80) - r.col(i)).norm(), 0.1, 1e-12) << i;
    EXPECT_LT(BruteDistance(r.col(i), rect), 1e-15);
  }
  // A coarse ellipse resampled densely: samples on the polyline, chords equal to P / n except
  // where they cut a vertex.
  const Eigen::Matrix2Xd e = testing::Ellipse(2.0, 1.0, 60, 0.1, Eigen::Vector2d(4, -1));
  const int n = 997;
  const Eigen::Matrix2Xd re = ResampleByArcLength(e, n);
  const double spacing = Perimeter(e) / n;
  for (int i = 0; i < n; ++i) {
    EXPECT_LT(BruteDistance(re.col(i), e), 1e-12);
    const double chord = (re.col((i + 1) % n) - re.col(i)).norm();
    EXPECT_LE(chord, spacing * (1 + 1e-12));
    EXPECT_GT(chord, spacing * 0.99);
  }
  EXPECT_LE(Perimeter(re), Perimeter(e));  // chords cut the 60 vertices
  EXPECT_GT(Perimeter(re), Perimeter(e) * (1 - 1e-3));
  const Eigen::Matrix2Xd rs = ResampleBySpacing(e, 0.05);
  EXPECT_EQ(rs.cols(), static_cast<Eigen::Index>(std::round(Perimeter(e) / 0.05)));
  EXPECT_THROW(ResampleByArcLength(e, 2), InputError);
  EXPECT_THROW(ResampleBySpacing(e, 0.0), InputError);
  EXPECT_THROW(ResampleBySpacing(e, NAN), InputError);
  EXPECT_THROW(ResampleByArcLength(Eigen::Matrix2Xd::Zero(2, 5), 10), InputError);
  // Zero-length segments are skipped.
  Eigen::Matrix2Xd dup(2, 5);
  dup << 0, 1, 1, 1, 0,  //
      0, 0, 0, 1, 1;
  const Eigen::Matrix2Xd rd = ResampleByArcLength(dup, 8);
  EXPECT_TRUE(rd.allFinite());
  EXPECT_NEAR((rd.col(1) - rd.col(0)).norm(), 0.5, 1e-15);
}

// The positions behind the resampling: on a 3 x 1 rectangle (perimeter 8), 16 equal arc lengths
// fall at known segments and fractions; a zero-length segment is never named; a polyline of no
// finite length is refused.
TEST(SketchPrep, EqualArcLengthPositionsAreWhereTheLengthsFall) {
  Eigen::Matrix2Xd rect(2, 4);
  rect << 0, 3, 3, 0,  //
      0, 0, 1, 1;
  const std::vector<PolylinePosition> p = EqualArcLengthPositions(rect, 16);
  ASSERT_EQ(p.size(), 16u);
  const Eigen::Index segment[16] = {0, 0, 0, 0, 0, 0, 1, 1, 2, 2, 2, 2, 2, 2, 3, 3};
  const double fraction[16] = {0,       1.0 / 6, 2.0 / 6, 3.0 / 6, 4.0 / 6, 5.0 / 6, 0, 0.5,
                               0,       1.0 / 6, 2.0 / 6, 3.0 / 6, 4.0 / 6, 5.0 / 6, 0, 0.5};
  for (int k = 0; k < 16; ++k) {
    EXPECT_EQ(p[k].segment, segment[k]) << k;
    EXPECT_NEAR(p[k].fraction, fraction[k], 1e-15) << k;
  }
  Eigen::Matrix2Xd dup(2, 5);
  dup << 0, 1, 1, 1, 0,  //
      0, 0, 0, 1, 1;
  for (const PolylinePosition& q : EqualArcLengthPositions(dup, 8)) EXPECT_NE(q.segment, 1);
  EXPECT_THROW(EqualArcLengthPositions(Eigen::Matrix2Xd::Zero(2, 5), 4), InputError);
  Eigen::Matrix2Xd nan = rect;
  nan(0, 2) = NAN;
  EXPECT_THROW(EqualArcLengthPositions(nan, 4), InputError);
  EXPECT_THROW(EqualArcLengthPositions(rect, 0), InputError);
}

TEST(SketchPrep, SmoothingRemovesJitterWithoutShrinking) {
  const int n = 400;
  Eigen::Matrix2Xd noisy = testing::Circle(1.0, n);
  for (int i = 0; i < n; ++i) {
    const double wobble = 0.01 * std::sin(1.0 + 2.7 * i * i);  // deterministic jitter
    noisy.col(i) *= 1.0 + wobble;
  }
  auto radial_rms = [](const Eigen::Matrix2Xd& p) {
    const Eigen::VectorXd r = p.colwise().norm().transpose();
    return std::sqrt((r.array() - r.mean()).square().mean());
  };
  const Eigen::Matrix2Xd smooth = SmoothClosed(noisy, 10);
  EXPECT_LT(radial_rms(smooth), radial_rms(noisy) / 1.8);
  EXPECT_NEAR(smooth.colwise().norm().mean(), 1.0, 1e-3);
  // Point-to-point zigzag (the highest frequency) is removed almost entirely.
  Eigen::Matrix2Xd zigzag = testing::Circle(1.0, n);
  for (int i = 0; i < n; ++i) zigzag.col(i) *= (i % 2 == 0) ? 1.01 : 0.99;
  EXPECT_LT(radial_rms(SmoothClosed(zigzag, 3)), 1e-2 * radial_rms(zigzag));
  EXPECT_NEAR(SmoothClosed(zigzag, 3).colwise().norm().mean(), 1.0, 1e-3);
  EXPECT_EQ(SmoothClosed(noisy, 0), noisy);
}

TEST(SketchPrep, NormalisationHasUnitMeanRadiusAndInverts) {
  const Eigen::Matrix2Xd c = testing::Circle(5.0, 256, 0.0, Eigen::Vector2d(3, -2));
  const Normalisation nc = NormaliseSketch(c);
  EXPECT_LT((nc.centre - Eigen::Vector2d(3, -2)).norm(), 1e-12);
  EXPECT_NEAR(nc.scale, 5.0, 5.0 * 1e-4);
  const Eigen::Matrix2Xd e = testing::Ellipse(3e-6, 1e-6, 100, 0.0, Eigen::Vector2d(1e-5, 2e-5));
  const Normalisation ne = NormaliseSketch(e);
  const Eigen::Matrix2Xd u = ToNormalised(ne, e);
  EXPECT_NEAR(ResampleByArcLength(u, 512).colwise().norm().mean(), 1.0, 2e-3);
  EXPECT_LT(u.rowwise().mean().norm(), 1e-12);
  EXPECT_LT((FromNormalised(ne, u) - e).cwiseAbs().maxCoeff(), 1e-20);
  EXPECT_TRUE(ne.FromNormalised(u.col(7)).isApprox(e.col(7), 1e-14));
  EXPECT_THROW(NormaliseSketch(Eigen::Matrix2Xd::Ones(2, 5)), InputError);
}

}  // namespace
}  // namespace sddt
