// Admissibility: closed, simple, non-degenerate; warnings; JSON; scale invariance; the CLI.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sddt/admissibility.hpp"
#include "sddt/constants.hpp"
#include "sddt/error.hpp"
#include "sddt/sketch.hpp"
#include "testing/cli.hpp"
#include "testing/shapes.hpp"

namespace sddt {
namespace {


bool HasText(const std::vector<std::string>& list, const std::string& text) {
  for (const auto& s : list) {
    if (s.find(text) != std::string::npos) return true;
  }
  return false;
}
std::string Joined(const std::vector<std::string>& list) {
  std::string all;
  for (const auto& s : list) all += s + " | ";
  return all;
}

// An arc of the unit circle leaving a gap of `gap_angle` radians between its ends.
Eigen::Matrix2Xd OpenArc(double gap_angle, int n) {
  Eigen::Matrix2Xd p(2, n);
  for (int k = 0; k < n; ++k) {
    const double t = (2 * kPi - gap_angle) * k / (n - 1);
    p.col(k) = Eigen::Vector2d(std::cos(t), std::sin(t));
  }
  return p;
}

// Exact-enough intersection of segments [a, b] and [c, d] (brute force reference).
bool SegmentIntersection(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                         const Eigen::Vector2d& c, const Eigen::Vector2d& d, Eigen::Vector2d* x) {
  const Eigen::Vector2d r = b - a, s = d - c;
  const double den = r.x() * s.y() - r.y() * s.x();
  if (den == 0.0) return false;
  const Eigen::Vector2d ac = c - a;
  const double t = (ac.x() * s.y() - ac.y() * s.x()) / den;
  const double u = (ac.x() * r.y() - ac.y() * r.x()) / den;
  if (t <= 0 || t >= 1 || u <= 0 || u >= 1) return false;
  *x = a + t * r;
  return true;
}

TEST(Admissibility, EllipseIsAdmissible) {
  const int n = 120;
  const Eigen::Matrix2Xd e = testing::Ellipse(2.0, 1.0, n, 0.3, Eigen::Vector2d(1, 1));
  const AdmissibilityReport r = CheckAdmissibility(e);
  EXPECT_TRUE(r.admissible) << Joined(r.errors);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.simple);
  EXPECT_TRUE(r.crossings.empty());
  EXPECT_TRUE(r.errors.empty());
  EXPECT_EQ(r.orientation, "ccw");
  EXPECT_EQ(r.points, n);
  EXPECT_NEAR(r.area, 0.5 * n * 2.0 * std::sin(2 * kPi / n), 1e-12);
  EXPECT_NEAR(r.perimeter, Perimeter(e), 1e-12);
  // The gap is one ordinary segment, closed automatically and reported.
  EXPECT_NEAR(r.gap, (e.col(n - 1) - e.col(0)).norm(), 1e-15);
  EXPECT_NEAR(r.gap_fraction, r.gap / r.perimeter, 1e-15);
  EXPECT_TRUE(HasText(r.warnings, "closed the gap")) << Joined(r.warnings);
  EXPECT_FALSE(HasText(r.warnings, "corner")) << Joined(r.warnings);
  EXPECT_FALSE(HasText(r.warnings, "neck")) << Joined(r.warnings);
  EXPECT_EQ(r.cleaned, e);
}

TEST(Admissibility, ExplicitClosureAndDuplicatesAreCleanedUp) {
  const Eigen::Matrix2Xd c = testing::Circle(1.0, 40);
  Eigen::Matrix2Xd p(2, 43);
  p << c.leftCols(10), c.col(9), c.col(9), c.rightCols(30), c.col(0);
  const AdmissibilityReport r = CheckAdmissibility(p);
  EXPECT_TRUE(r.admissible) << Joined(r.errors);
  EXPECT_EQ(r.points, 40);
  EXPECT_EQ(r.gap, 0.0);
  EXPECT_EQ(r.cleaned, c);
  EXPECT_TRUE(HasText(r.warnings, "removed 2 exact consecutive duplicate points"));
  EXPECT_FALSE(HasText(r.warnings, "closed the gap"));
}

TEST(Admissibility, OrientationClockwiseIsAWarning) {
  const Eigen::Matrix2Xd cw = testing::Reversed(testing::Circle(1.0, 64));
  const AdmissibilityReport r = CheckAdmissibility(cw);
  EXPECT_TRUE(r.admissible);
  EXPECT_EQ(r.orientation, "cw");
  EXPECT_TRUE(HasText(r.warnings, "clockwise"));
  EXPECT_FALSE(HasText(CheckAdmissibility(testing::Circle(1.0, 64)).warnings, "clockwise"));
}

TEST(Admissibility, FigureEightCrossesAtTheOrigin) {
  const int n = 100;
  const AdmissibilityReport r = CheckAdmissibility(testing::FigureEight(n));
  EXPECT_FALSE(r.admissible);
  EXPECT_TRUE(r.closed);
  EXPECT_FALSE(r.simple);
  ASSERT_EQ(r.crossings.size(), 1u);
  EXPECT_LT(r.crossings[0].point.norm(), 1e-12);
  EXPECT_EQ(r.crossings[0].segment_i, testing::FigureEightCrossingSegmentA(n));
  EXPECT_EQ(r.crossings[0].segment_j, testing::FigureEightCrossingSegmentB(n));
  EXPECT_FALSE(r.crossings[0].touching);
  EXPECT_TRUE(HasText(r.errors, "not simple")) << Joined(r.errors);
  EXPECT_EQ(r.cleaned.cols(), 0);
}

TEST(Admissibility, TouchingLoopReportsTheTouchingVertex) {
  const AdmissibilityReport r = CheckAdmissibility(testing::TouchingLoop());
  EXPECT_FALSE(r.admissible);
  EXPECT_FALSE(r.simple);
  ASSERT_EQ(r.crossings.size(), 1u) << r.ToText();
  EXPECT_EQ(r.crossings[0].point, Eigen::Vector2d(2, 0));
  EXPECT_TRUE(r.crossings[0].touching);
  // The pass through vertex 4 is named by the segment ending there (3).
  EXPECT_EQ(r.crossings[0].segment_i, testing::kTouchingLoopSegment);
  EXPECT_EQ(r.crossings[0].segment_j, testing::kTouchingLoopVertex - 1);
  EXPECT_TRUE(HasText(r.errors, "touching at (2, 0) between segments 0 and 3")) << Joined(r.errors);
}

TEST(Admissibility, RepeatedVertexIsATouching) {
  // A bow tie through a shared vertex: (0,0) visited twice; the last edge subdivided so that the
  // closing gap is small.
  Eigen::Matrix2Xd p(2, 10);
  p << 0, 2, 2, 0, -2, -2, -1.6, -1.2, -0.8, -0.4,  //
      0, -1, 1, 0, 1, -1, -0.8, -0.6, -0.4, -0.2;
  const AdmissibilityReport r = CheckAdmissibility(p);
  EXPECT_FALSE(r.simple);
  ASSERT_EQ(r.crossings.size(), 1u) << r.ToText();
  EXPECT_EQ(r.crossings[0].point, Eigen::Vector2d(0, 0));
  EXPECT_TRUE(r.crossings[0].touching);
  EXPECT_EQ(r.crossings[0].segment_i, 2);  // ends at vertex 3
  EXPECT_EQ(r.crossings[0].segment_j, 9);  // the closing segment ends at vertex 0
}

TEST(Admissibility, SpiralCrossesItsClosingChord) {
  const int n = 200;
  const Eigen::Matrix2Xd s = testing::SpiralCrossingChord(n);
  // Its end runs 0.3 rad past its start, beside it: a hand-drawn overshoot, which the repair
  // trims; the strict check locates the crossing of its closing chord.
  const AdmissibilityReport repaired = CheckAdmissibility(s);
  EXPECT_TRUE(repaired.admissible) << repaired.ToText();
  ASSERT_EQ(repaired.repairs.size(), 1u) << repaired.ToText();
  EXPECT_EQ(repaired.repairs[0].kind, StrokeRepair::Kind::kOvershoot);
  AdmissibilityOptions strict;
  strict.repair.enabled = false;
  const AdmissibilityReport r = CheckAdmissibility(s, strict);
  EXPECT_TRUE(r.closed) << Joined(r.errors);
  EXPECT_LT(r.gap_fraction, 0.05);
  EXPECT_FALSE(r.simple);
  EXPECT_FALSE(r.admissible);
  // Reference: brute-force intersection of the chord with every other segment.
  int expected_segment = -1;
  Eigen::Vector2d expected_point;
  for (int k = 1; k < n - 2; ++k) {
    Eigen::Vector2d x;
    if (SegmentIntersection(s.col(n - 1), s.col(0), s.col(k), s.col(k + 1), &x)) {
      ASSERT_EQ(expected_segment, -1) << "the test shape should cross once";
      expected_segment = k;
      expected_point = x;
    }
  }
  ASSERT_GE(expected_segment, 0);
  EXPECT_NEAR(std::atan2(expected_point.y(), expected_point.x()), 0.24, 0.02);
  ASSERT_EQ(r.crossings.size(), 1u) << r.ToText();
  EXPECT_EQ(r.crossings[0].segment_i, expected_segment);
  EXPECT_EQ(r.crossings[0].segment_j, n - 1);
  EXPECT_LT((r.crossings[0].point - expected_point).norm(), 1e-14);
}

TEST(Admissibility, DegenerateSketchesAreInadmissible) {
  const AdmissibilityReport collinear = CheckAdmissibility(testing::CollinearPoints(3));
  EXPECT_FALSE(collinear.admissible);
  EXPECT_TRUE(HasText(collinear.errors, "distinct")) << Joined(collinear.errors);
  const AdmissibilityReport collinear10 = CheckAdmissibility(testing::CollinearPoints(10));
  EXPECT_FALSE(collinear10.admissible);
  EXPECT_TRUE(HasText(collinear10.errors, "collinear")) << Joined(collinear10.errors);
  AdmissibilityOptions three;
  three.min_points = 3;
  EXPECT_TRUE(HasText(CheckAdmissibility(testing::CollinearPoints(3), three).errors, "collinear"));

  const AdmissibilityReport same = CheckAdmissibility(Eigen::Matrix2Xd::Constant(2, 10, 1.5));
  EXPECT_FALSE(same.admissible);
  EXPECT_EQ(same.points, 1);
  EXPECT_TRUE(HasText(same.errors, "only 1 distinct point")) << Joined(same.errors);
  EXPECT_FALSE(CheckAdmissibility(Eigen::Matrix2Xd(2, 0)).admissible);

  Eigen::Matrix2Xd square(2, 5);  // explicitly closed
  square << 0, 1, 1, 0, 0,        //
      0, 0, 1, 1, 0;
  EXPECT_FALSE(CheckAdmissibility(square).admissible);  // 4 < min_points
  AdmissibilityOptions four;
  four.min_points = 4;
  EXPECT_TRUE(CheckAdmissibility(square, four).admissible);

  // A needle: simple, but encloses almost no area for its perimeter.
  Eigen::Matrix2Xd needle(2, 7);
  needle << 0, 1, 2, 3, 2, 1, 0,  //
      0, 0, 0, 0, 1e-5, 1e-5, 1e-5;
  const AdmissibilityReport thin = CheckAdmissibility(needle);
  EXPECT_TRUE(thin.simple);
  EXPECT_FALSE(thin.admissible);
  EXPECT_TRUE(HasText(thin.errors, "almost no area")) << Joined(thin.errors);

  Eigen::Matrix2Xd nan = testing::Circle(1.0, 10);
  nan(1, 4) = NAN;
  const AdmissibilityReport bad = CheckAdmissibility(nan);
  EXPECT_FALSE(bad.admissible);
  EXPECT_TRUE(HasText(bad.errors, "point 4 is not finite"));
}

TEST(Admissibility, SmallGapClosesLargeGapIsRefused) {
  const AdmissibilityReport small = CheckAdmissibility(OpenArc(0.01 * 2 * kPi, 200));
  EXPECT_TRUE(small.admissible) << Joined(small.errors);
  EXPECT_TRUE(small.closed);
  EXPECT_NEAR(small.gap_fraction, 0.01, 1e-3);
  EXPECT_TRUE(HasText(small.warnings, "closed the gap")) << Joined(small.warnings);

  const AdmissibilityReport large = CheckAdmissibility(OpenArc(0.2 * 2 * kPi, 200));
  EXPECT_FALSE(large.admissible);
  EXPECT_FALSE(large.closed);
  EXPECT_GT(large.gap_fraction, 0.15);
  EXPECT_NEAR(large.gap, 2 * std::sin(0.2 * kPi), 1e-12);
  EXPECT_TRUE(HasText(large.errors, "not closed")) << Joined(large.errors);
  char gap_text[32];
  std::snprintf(gap_text, sizeof gap_text, "is %.6g", large.gap);
  EXPECT_TRUE(HasText(large.errors, gap_text)) << Joined(large.errors);
  EXPECT_TRUE(large.simple);  // the open curve does not cross itself

  AdmissibilityOptions lenient;
  lenient.max_gap_fraction = 0.25;
  EXPECT_TRUE(CheckAdmissibility(OpenArc(0.2 * 2 * kPi, 200), lenient).admissible);
  AdmissibilityOptions strict;
  strict.max_gap_fraction = 0.005;
  EXPECT_FALSE(CheckAdmissibility(OpenArc(0.01 * 2 * kPi, 200), strict).admissible);
}

TEST(Admissibility, OpenCurveCrossingsAreReportedWithoutTheChord) {
  // A loop that crosses itself and leaves a large gap.
  Eigen::Matrix2Xd p(2, 6);
  p << 0, 4, 4, 2, 2, 2,  //
      0, 0, 2, 2, -1, -3;
  const AdmissibilityReport r = CheckAdmissibility(p);
  EXPECT_FALSE(r.closed);
  EXPECT_FALSE(r.simple);
  ASSERT_EQ(r.crossings.size(), 1u) << r.ToText();
  EXPECT_EQ(r.crossings[0].point, Eigen::Vector2d(2, 0));
  EXPECT_EQ(r.crossings[0].segment_i, 0);
  EXPECT_EQ(r.crossings[0].segment_j, 3);
}

TEST(Admissibility, CornerAndNeckWarnings) {
  EXPECT_FALSE(
      HasText(CheckAdmissibility(testing::RoundedSquare(1.0, 0.3, 200)).warnings, "corner"));
  const AdmissibilityReport square = CheckAdmissibility(testing::RoundedSquare(1.0, 0.0, 200));
  EXPECT_TRUE(square.admissible);
  EXPECT_TRUE(HasText(square.warnings, "4 sharp corners")) << Joined(square.warnings);
  const AdmissibilityReport star = CheckAdmissibility(testing::Star(5, 1.0, 0.5));
  EXPECT_TRUE(star.admissible) << Joined(star.errors);
  EXPECT_TRUE(HasText(star.warnings, "sharp corner")) << Joined(star.warnings);

  Eigen::Matrix2Xd slab(2, 4);
  slab << 0, 1, 1, 0,  //
      0, 0, 0.01, 0.01;
  const AdmissibilityReport thin = CheckAdmissibility(ResampleByArcLength(slab, 400));
  EXPECT_TRUE(thin.admissible) << Joined(thin.errors);
  EXPECT_TRUE(HasText(thin.warnings, "narrow neck")) << Joined(thin.warnings);
  EXPECT_FALSE(HasText(CheckAdmissibility(testing::Circle(1, 100)).warnings, "neck"));
  AdmissibilityOptions no_necks;
  no_necks.neck_fraction = 0.0;
  EXPECT_FALSE(
      HasText(CheckAdmissibility(ResampleByArcLength(slab, 400), no_necks).warnings, "neck"));
}

TEST(Admissibility, ScribbleIsRefusedQuickly) {
  // Random points: O(n^2) crossings. The report lists the first 100 and counts a lower bound.
  const AdmissibilityReport r = CheckAdmissibility(testing::BoxPoints(3000, 0.0, 1.0, 5));
  EXPECT_FALSE(r.admissible);
  EXPECT_FALSE(r.simple);
  EXPECT_EQ(r.crossings.size(), 100u);
  EXPECT_TRUE(HasText(r.errors, "at least")) << Joined(r.errors);
}

TEST(Admissibility, OptionsAreValidated) {
  std::string why;
  EXPECT_TRUE(AdmissibilityOptions().IsValid(&why));
  AdmissibilityOptions o;
  o.max_gap_fraction = -0.1;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_gap_fraction"), std::string::npos);
  EXPECT_THROW(CheckAdmissibility(testing::Circle(1, 10), o), InputError);
  o = AdmissibilityOptions();
  o.corner_angle_deg = NAN;
  EXPECT_FALSE(o.IsValid(&why));
  o = AdmissibilityOptions();
  o.min_points = 2;
  EXPECT_FALSE(o.IsValid(&why));
}

TEST(Admissibility, JsonHasTheContractFields) {
  const nlohmann::json j =
      nlohmann::json::parse(CheckAdmissibility(testing::FigureEight(40)).ToJson());
  for (const char* key : {"admissible", "closed", "gap", "simple", "crossings", "orientation",
                          "points", "area", "perimeter", "warnings", "errors"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_TRUE(j["admissible"].is_boolean());
  EXPECT_FALSE(j["admissible"].get<bool>());
  EXPECT_TRUE(j["closed"].get<bool>());
  EXPECT_FALSE(j["simple"].get<bool>());
  EXPECT_TRUE(j["gap"].is_number());
  EXPECT_TRUE(j["orientation"] == "ccw" || j["orientation"] == "cw");
  EXPECT_EQ(j["points"].get<int>(), 40);
  ASSERT_EQ(j["crossings"].size(), 1u);
  EXPECT_EQ(j["crossings"][0]["point"].size(), 2u);
  EXPECT_EQ(j["crossings"][0]["segments"], nlohmann::json::array({19, 39}));
  EXPECT_TRUE(j["warnings"].is_array());
  EXPECT_FALSE(j["errors"].empty());
}

// Same verdicts and relative numbers at 1e-6 and 1e9 scale (with an offset) as at unit scale.
TEST(Admissibility, ScaleInvariance) {
  const std::vector<Eigen::Matrix2Xd> shapes = {testing::Ellipse(2, 1, 100),
                                                testing::Star(5, 1.0, 0.5),
                                                testing::RoundedSquare(1, 0.0, 80),
                                                testing::FigureEight(60),
                                                testing::TouchingLoop(),
                                                testing::SpiralCrossingChord(150),
                                                OpenArc(0.01 * 2 * kPi, 100),
                                                OpenArc(0.2 * 2 * kPi, 100),
                                                testing::CollinearPoints(8),
                                                testing::Reversed(testing::Circle(1, 30))};
  for (size_t k = 0; k < shapes.size(); ++k) {
    const AdmissibilityReport unit = CheckAdmissibility(shapes[k]);
    for (const double s : {1e-6, 1e9}) {
      const Eigen::Vector2d offset(0.37 * s, -1.3 * s);
      const AdmissibilityReport r = CheckAdmissibility(testing::Transformed(shapes[k], s, offset));
      SCOPED_TRACE("shape " + std::to_string(k) + " scale " + std::to_string(s));
      EXPECT_EQ(r.admissible, unit.admissible);
      EXPECT_EQ(r.closed, unit.closed);
      EXPECT_EQ(r.simple, unit.simple);
      EXPECT_EQ(r.orientation, unit.orientation);
      EXPECT_EQ(r.points, unit.points);
      EXPECT_EQ(r.warnings.size(), unit.warnings.size())
          << Joined(r.warnings) << " vs " << Joined(unit.warnings);
      EXPECT_EQ(r.errors.size(), unit.errors.size()) << Joined(r.errors);
      EXPECT_NEAR(r.gap_fraction, unit.gap_fraction, 1e-9);
      EXPECT_NEAR(r.area / (s * s), unit.area, 1e-9 * std::max(1.0, unit.area));
      EXPECT_NEAR(r.perimeter / s, unit.perimeter, 1e-9 * unit.perimeter);
      ASSERT_EQ(r.crossings.size(), unit.crossings.size());
      for (size_t c = 0; c < r.crossings.size(); ++c) {
        EXPECT_EQ(r.crossings[c].segment_i, unit.crossings[c].segment_i);
        EXPECT_EQ(r.crossings[c].segment_j, unit.crossings[c].segment_j);
        EXPECT_EQ(r.crossings[c].touching, unit.crossings[c].touching);
        EXPECT_LT(((r.crossings[c].point - offset) / s - unit.crossings[c].point).norm(), 1e-9);
      }
    }
  }
}

// ---- the sddt validate command ----------------------------------------------------------------

class ValidateCli : public testing::CliTest {
 protected:
  // Runs `sddt validate ARGS`, returns the exit status and the stdout.
  int Run(const std::string& args, std::string* out = nullptr) {
    last_ = CliTest::Run("validate " + args);
    if (out) *out = last_.out;
    return last_.code;
  }
  std::string Stderr() const { return last_.err; }
  testing::CliResult last_;
};

TEST_F(ValidateCli, ExitCodesAndJson) {
  WriteSketchCsv(testing::Ellipse(3, 1, 80), Path("ellipse.csv"));
  std::string out;
  EXPECT_EQ(Run("\"" + Path("ellipse.csv") + "\"", &out), 0) << Stderr();
  EXPECT_NE(out.find("admissible: yes"), std::string::npos) << out;

  EXPECT_EQ(Run("--json \"" + Path("ellipse.csv") + "\"", &out), 0);
  const nlohmann::json ok = nlohmann::json::parse(out);
  EXPECT_TRUE(ok["admissible"].get<bool>());
  EXPECT_EQ(ok["points"].get<int>(), 80);

  WriteSketchCsv(testing::FigureEight(50), Path("eight.csv"));
  EXPECT_EQ(Run("\"" + Path("eight.csv") + "\" --json", &out), 3);
  const nlohmann::json eight = nlohmann::json::parse(out);
  EXPECT_FALSE(eight["simple"].get<bool>());
  EXPECT_EQ(eight["crossings"][0]["segments"], nlohmann::json::array({24, 49}));

  WriteSketchCsv(OpenArc(0.2 * 2 * kPi, 100), Path("arc.csv"));
  EXPECT_EQ(Run("\"" + Path("arc.csv") + "\""), 3);
  EXPECT_EQ(Run("\"" + Path("arc.csv") + "\" --max-gap 0.3"), 0);

  std::ofstream(Path("bad.csv")) << "x,y\n1,2\n3,oops\n";
  EXPECT_EQ(Run("\"" + Path("bad.csv") + "\""), 1);
  EXPECT_NE(Stderr().find("bad.csv:3:"), std::string::npos) << Stderr();
  EXPECT_EQ(Run("\"" + Path("missing.csv") + "\""), 1);
  EXPECT_EQ(Run(""), 2);  // usage: the sketch is required
  EXPECT_EQ(Run("--help", &out), 0);
  EXPECT_NE(out.find("--max-gap"), std::string::npos);

  // Reader clean-up is reported.
  {
    const Eigen::Matrix2Xd c = testing::Circle(1.0, 24);
    std::ofstream json(Path("dups.json"));
    json << "{\"points\": [\n";
    for (int i = 0; i < c.cols(); ++i) {
      const int copies = i == 5 ? 2 : 1;  // line 8 repeats line 7
      for (int k = 0; k < copies; ++k) {
        json << "[" << c(0, i) << ", " << c(1, i) << "]"
             << (i + 1 < c.cols() || k + 1 < copies ? ",\n" : "\n");
      }
    }
    json << "]}\n";
  }
  EXPECT_EQ(Run("--json \"" + Path("dups.json") + "\"", &out), 0) << out;
  EXPECT_NE(out.find("removed 1 exact consecutive duplicate point (line 8)"), std::string::npos)
      << out;
}

}  // namespace
}  // namespace sddt
