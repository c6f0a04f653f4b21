// Hand-drawn strokes: the repairs accept what a person draws (overshoot, undershoot, jitter
// loops, hesitation, spikes, pen lifts) and still refuse what they meant (a figure-eight, a
// double tracing, a real loop).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sddt/admissibility.hpp"
#include "sddt/error.hpp"
#include "sddt/evaluation.hpp"
#include "sddt/fit.hpp"
#include "sddt/inn.hpp"
#include "sddt/polyline_distance.hpp"
#include "sddt/sketch.hpp"
#include "sddt/stroke_repair.hpp"
#include "testing/cli.hpp"
#include "testing/shapes.hpp"

namespace sddt {
namespace {

using testing::HandStroke;
using testing::FitStudyHandStroke;
using testing::HandStrokeParams;

const std::string kSilhouettes = std::string(SDDT_SOURCE_DIR) + "/datasets/silhouettes/";
constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix2Xd Outline(const std::string& name) {
  return ReadSketch(kSilhouettes + name + ".csv").points;
}

std::vector<std::string> AllSilhouettes() { return testing::ManifestNames(kSilhouettes); }

int Count(const AdmissibilityReport& r, StrokeRepair::Kind kind) {
  return static_cast<int>(std::count_if(r.repairs.begin(), r.repairs.end(),
                                        [kind](const StrokeRepair& x) { return x.kind == kind; }));
}

AdmissibilityOptions NoRepair() {
  AdmissibilityOptions o;
  o.repair.enabled = false;
  return o;
}

// Hausdorff distance between the closed curve and the closed outline (both directions).
double DistanceTo(const Eigen::Matrix2Xd& curve, const Eigen::Matrix2Xd& outline) {
  return HausdorffPolylines(curve, outline, 1e-6 * BoundingBoxDiagonal(outline)).value;
}

std::string Describe(const AdmissibilityReport& r) { return r.ToText(); }

TEST(StrokeRepair, CleanOutlinesAreNotTouched) {
  // Every dataset silhouette as traced: no repair, the same cleaned curve as the strict check.
  const std::vector<std::string> names = AllSilhouettes();
  ASSERT_GE(names.size(), 50u);
  for (const std::string& name : names) {
    const Eigen::Matrix2Xd p = Outline(name);
    const AdmissibilityReport repaired = CheckAdmissibility(p);
    const AdmissibilityReport strict = CheckAdmissibility(p, NoRepair());
    ASSERT_TRUE(repaired.admissible) << name << "\n" << Describe(repaired);
    EXPECT_TRUE(repaired.repairs.empty()) << name << "\n" << Describe(repaired);
    EXPECT_EQ(repaired.cleaned, strict.cleaned) << name;
  }
}

TEST(StrokeRepair, HandStrokesFromEveryOutlineAreAccepted) {
  // Uneven spacing, 0.3-1 px of jitter, 2-6 % overshoot or 1-4 % undershoot, a hesitation and a
  // 3 px spike: accepted, and the repaired stroke stays on the outline (within the jitter).
  const std::vector<std::string> names = AllSilhouettes();
  int refused_strict = 0, strokes = 0;
  std::vector<double> over_ratios, under_ratios;
  std::vector<std::string> refused_gap_crossing;
  for (size_t s = 0; s < names.size(); ++s) {
    const Eigen::Matrix2Xd outline = Outline(names[s]);
    for (unsigned variant = 0; variant < 2; ++variant) {
      HandStrokeParams h;
      h.points = static_cast<int>(Perimeter(outline) / 3.0);  // a mouse sample every 3 px
      h.seed = static_cast<unsigned>(17 * s + variant + 1);
      h.start = 0.13 * static_cast<double>(s % 7);
      h.jitter = 0.3 + 0.7 * ((s + variant) % 4) / 3.0;
      if (variant == 0) {
        h.overshoot = 0.02 + 0.04 * static_cast<double>(s % 5) / 4.0;
      } else {
        h.undershoot = 0.01 + 0.03 * static_cast<double>(s % 4) / 3.0;
      }
      // The same hand without the defects: one lap, no hesitation, no spike.
      HandStrokeParams plain = h;
      plain.overshoot = plain.undershoot = 0.0;
      const Eigen::Matrix2Xd reference = HandStroke(outline, plain);
      h.hesitation_at = 0.3;
      h.spike = 3.0;
      h.spike_at = 0.7;
      Eigen::Vector2d tip;
      const Eigen::Matrix2Xd stroke = HandStroke(outline, h, &tip);
      const AdmissibilityReport r = CheckAdmissibility(stroke);
      ++strokes;
      const std::string what = names[s] + " variant " + std::to_string(variant);
      if (!r.admissible && variant == 1 && r.errors.size() == 2 &&
          r.errors.back().find("is the gap closed automatically") != std::string::npos) {
        // An undershoot whose straight closing line cuts across the shape (a start in a
        // concavity): refused with that reason, the one case no repair can guess.
        refused_gap_crossing.push_back(what);
        continue;
      }
      ASSERT_TRUE(r.admissible) << what << "\n" << Describe(r);
      EXPECT_EQ(Count(r, StrokeRepair::Kind::kOvershoot), variant == 0 ? 1 : 0) << what << "\n"
                                                                                << Describe(r);
      EXPECT_EQ(Count(r, StrokeRepair::Kind::kHesitation), 1) << what << "\n" << Describe(r);
      // The spike is gone, found at its tip (as a spike, or as a loop where its jitter made it
      // cross itself; jitter makes a few more, a pixel or two long).
      EXPECT_TRUE(std::any_of(r.repairs.begin(), r.repairs.end(),
                              [&tip](const StrokeRepair& x) {
                                return (x.kind == StrokeRepair::Kind::kSpike ||
                                        x.kind == StrokeRepair::Kind::kLoop) &&
                                       (x.point - tip).norm() < 3.5;
                              }))
          << what << "\n"
          << r.ToJson();
      EXPECT_GT((r.cleaned.colwise() - tip).colwise().norm().minCoeff(), 1e-9) << what;
      EXPECT_LE(HausdorffPointsToPolyline(r.cleaned, outline).a_to_b, 4.0 * h.jitter + 0.6) << what;
      // As long as one lap of the same hand, repaired alike (an overshoot left in would add
      // 2-6 %), less the stretch an undershoot did not draw, which the closing chord spans.
      const AdmissibilityReport lap = CheckAdmissibility(reference);
      ASSERT_TRUE(lap.admissible) << what << "\n" << Describe(lap);
      const double ratio = Perimeter(r.cleaned) / Perimeter(lap.cleaned);
      (variant == 0 ? over_ratios : under_ratios).push_back(ratio);
      EXPECT_LE(ratio, 1.02) << what;
      // (At 1 px of jitter on 3 px samples the jitter loops cut off shorten it by up to 5 %.)
      EXPECT_GE(ratio, 1.0 - 1.5 * h.undershoot - 0.06) << what;
      // Nothing of the shape was cut away with an overshoot: every outline point is near the
      // repaired curve (an undershoot's chord spans a stretch that was never drawn).
      // (Sharp corners between 3 px samples leave up to about 1 % of the diagonal.)
      if (variant == 0) {
        EXPECT_LE(HausdorffPointsToPolyline(outline, r.cleaned).a_to_b,
                  4.0 * h.jitter + 0.01 * BoundingBoxDiagonal(outline))
            << what;
      }
      if (!CheckAdmissibility(stroke, NoRepair()).admissible) ++refused_strict;
    }
  }
  // The strict check refuses the overshooting ones at least (the point of the repair).
  EXPECT_GE(refused_strict, strokes / 2);
  // At most one stroke in fifty.
  EXPECT_LE(refused_gap_crossing.size(), names.size() * 2 / 50);
  for (const std::string& what : refused_gap_crossing)
    std::printf("refused, its closing line crosses the stroke: %s\n", what.c_str());
  for (auto* ratios : {&over_ratios, &under_ratios}) {
    std::sort(ratios->begin(), ratios->end());
    std::printf("%s: repaired / one-lap length min %.4f median %.4f max %.4f (%zu strokes)\n",
                ratios == &over_ratios ? "overshoot" : "undershoot", ratios->front(),
                (*ratios)[ratios->size() / 2], ratios->back(), ratios->size());
  }
}

TEST(StrokeRepair, OvershootIsCutAtTheClosingCrossing) {
  // A circle of radius 100 drawn 4 % past its start: one overshoot repair of about 4 % of the
  // perimeter at the start, a simple closed curve after it.
  const Eigen::Matrix2Xd circle = testing::Circle(100.0, 400);
  HandStrokeParams h;
  h.overshoot = 0.04;
  h.jitter = 0.0;
  Eigen::Matrix2Xd stroke = HandStroke(circle, h);
  // The overshooting end (its last 15 points, about 4 %) drifts from outside the head to inside
  // it, so that it crosses the head instead of retracing it.
  for (int j = 0; j < 15; ++j) stroke.col(stroke.cols() - 15 + j) *= 1.003 - 0.006 * j / 14.0;
  EXPECT_FALSE(CheckAdmissibility(stroke, NoRepair()).admissible);
  const AdmissibilityReport r = CheckAdmissibility(stroke);
  ASSERT_TRUE(r.admissible) << Describe(r);
  ASSERT_EQ(r.repairs.size(), 1u) << Describe(r);
  const StrokeRepair& cut = r.repairs.front();
  EXPECT_EQ(cut.kind, StrokeRepair::Kind::kOvershoot);
  const double perimeter = 2 * kPi * 100.0;
  EXPECT_NEAR(cut.size / perimeter, 0.04, 0.01);
  EXPECT_LT((cut.point - Eigen::Vector2d(100.0, 0.0)).norm(), 0.03 * perimeter);
  EXPECT_NEAR(Perimeter(r.cleaned) / perimeter, 1.0, 0.01);
  EXPECT_EQ(r.gap, 0.0);  // closed at the crossing itself
  // The JSON lists it for the sketch window to draw.
  const std::string json = r.ToJson();
  EXPECT_NE(json.find("\"repairs\""), std::string::npos);
  EXPECT_NE(json.find("\"kind\": \"overshoot\""), std::string::npos);
}

TEST(StrokeRepair, OvershootBesideTheStartWithoutCrossingIsTrimmed) {
  // The tail runs 5 % of the perimeter alongside the head, 0.5 units outside it, never crossing.
  Eigen::Matrix2Xd stroke = HandStroke(testing::Circle(100.0, 400), {400, 0.0, 0.05});
  for (Eigen::Index k = 0; k < stroke.cols(); ++k)
    if (k > stroke.cols() / 2) stroke.col(k) *= 1.005;
  const AdmissibilityReport r = CheckAdmissibility(stroke);
  ASSERT_TRUE(r.admissible) << Describe(r);
  ASSERT_EQ(Count(r, StrokeRepair::Kind::kOvershoot), 1) << Describe(r);
  EXPECT_NEAR(Perimeter(r.cleaned) / (2 * kPi * 100.5), 1.0, 0.01);
}

TEST(StrokeRepair, JitterLoopIsCutOffAndReported) {
  // A circle with a loop 0.5 units across drawn into it at the top: removed, at its crossing.
  Eigen::Matrix2Xd circle = testing::Circle(100.0, 400);
  std::vector<Eigen::Vector2d> pts;
  for (Eigen::Index k = 0; k < circle.cols(); ++k) {
    pts.push_back(circle.col(k));
    if (k == 100) {  // at (0, 100), heading -x: a small clockwise curl
      const Eigen::Vector2d c = circle.col(k);
      pts.push_back(c + Eigen::Vector2d(-0.6, 0.0));
      pts.push_back(c + Eigen::Vector2d(-0.8, 0.5));
      pts.push_back(c + Eigen::Vector2d(-0.3, 0.5));
      pts.push_back(c + Eigen::Vector2d(-0.4, -0.2));
    }
  }
  Eigen::Matrix2Xd stroke(2, static_cast<Eigen::Index>(pts.size()));
  for (size_t k = 0; k < pts.size(); ++k) stroke.col(static_cast<Eigen::Index>(k)) = pts[k];
  const AdmissibilityReport strict = CheckAdmissibility(stroke, NoRepair());
  ASSERT_FALSE(strict.admissible);
  ASSERT_FALSE(strict.crossings.empty());
  const AdmissibilityReport r = CheckAdmissibility(stroke);
  ASSERT_TRUE(r.admissible) << Describe(r);
  ASSERT_EQ(Count(r, StrokeRepair::Kind::kLoop), 1) << Describe(r);
  const StrokeRepair& loop = r.repairs.front();
  EXPECT_LT((loop.point - strict.crossings.front().point).norm(), 1e-9);
  EXPECT_LT(loop.area, 0.5);
  EXPECT_GE(loop.first, 101);  // caller indices of the loop's points
  EXPECT_LE(loop.last, 104);
}

const StrokeRepair* FindKind(const AdmissibilityReport& r, StrokeRepair::Kind kind) {
  for (const StrokeRepair& x : r.repairs)
    if (x.kind == kind) return &x;
  return nullptr;
}

TEST(StrokeRepair, AThinStemWhoseSidesCrossIsUncrossedNotCut) {
  // A stem 40 units long and 1.2 wide on a circle of radius 1 200, its two sides crossing once
  // near its base (as jitter makes them cross on a stem one or two noise widths across). Cutting
  // that loop off, as a jitter loop is cut, would take the stem away with it: its points are
  // drawn the other way round instead, and the stem stays, tip and all.
  const Eigen::Matrix2Xd circle = testing::Circle(1200.0, 3000);
  const Eigen::Vector2d tip(1241.0, 0.0);
  std::vector<Eigen::Vector2d> pts;
  for (Eigen::Index k = 0; k < circle.cols(); ++k) {
    if (k == 0) {  // at (1 200, 0), heading +y: out on one side, back on the other, crossed
      for (const Eigen::Vector2d& q :
           {Eigen::Vector2d(1200, -0.6), Eigen::Vector2d(1204, -0.6), Eigen::Vector2d(1208, 0.6),
            Eigen::Vector2d(1240, 0.6), tip, Eigen::Vector2d(1240, -0.6),
            Eigen::Vector2d(1208, -0.6), Eigen::Vector2d(1204, 0.6), Eigen::Vector2d(1200, 0.6)})
        pts.push_back(q);
      continue;
    }
    pts.push_back(circle.col(k));
  }
  Eigen::Matrix2Xd stroke(2, static_cast<Eigen::Index>(pts.size()));
  for (size_t k = 0; k < pts.size(); ++k) stroke.col(static_cast<Eigen::Index>(k)) = pts[k];
  const AdmissibilityReport strict = CheckAdmissibility(stroke, NoRepair());
  ASSERT_FALSE(strict.admissible);
  ASSERT_EQ(strict.crossings.size(), 1u);
  const AdmissibilityReport r = CheckAdmissibility(stroke);
  ASSERT_TRUE(r.admissible) << Describe(r);
  ASSERT_EQ(Count(r, StrokeRepair::Kind::kLoop), 1) << Describe(r);
  const StrokeRepair& loop = *FindKind(r, StrokeRepair::Kind::kLoop);
  EXPECT_EQ(loop.description.rfind("uncrossed a thin loop", 0), 0u) << loop.description;
  EXPECT_LT((loop.point - strict.crossings.front().point).norm(), 1e-9);
  EXPECT_EQ(r.cleaned.cols(), stroke.cols());  // every drawn point kept
  EXPECT_LT((r.cleaned.colwise() - tip).colwise().norm().minCoeff(), 1e-9);
}

TEST(StrokeRepair, JitterIsSmoothedAndCornersStaySharp) {
  // The star (ten sharp corners) drawn one lap with 0.8 px of jitter at every pixel: one jitter
  // repair whose size estimates the noise; the smoothed stroke is much nearer the outline than
  // the stroke with the jitter left in, and every corner of the outline is still reached.
  const Eigen::Matrix2Xd outline = Outline("star");
  HandStrokeParams h;
  h.points = static_cast<int>(Perimeter(outline));
  h.jitter = 0.8;
  h.seed = 3;
  const Eigen::Matrix2Xd stroke = HandStroke(outline, h);
  AdmissibilityOptions keep;
  keep.repair.smooth_jitter = false;
  const AdmissibilityReport r = CheckAdmissibility(stroke);
  const AdmissibilityReport raw = CheckAdmissibility(stroke, keep);
  ASSERT_TRUE(r.admissible) << Describe(r);
  ASSERT_TRUE(raw.admissible) << Describe(raw);
  EXPECT_EQ(Count(raw, StrokeRepair::Kind::kJitter), 0);
  ASSERT_EQ(Count(r, StrokeRepair::Kind::kJitter), 1) << Describe(r);
  const StrokeRepair& jitter = *FindKind(r, StrokeRepair::Kind::kJitter);
  EXPECT_NEAR(jitter.size, h.jitter, 0.25 * h.jitter);
  EXPECT_NE(jitter.description.find("smoothed jitter"), std::string::npos);
  EXPECT_TRUE(std::any_of(r.warnings.begin(), r.warnings.end(), [](const std::string& w) {
    return w.find("smoothed jitter") != std::string::npos;
  })) << Describe(r);
  // Nearer on the whole (the root mean square distance of the points) and at the worst point.
  auto rms = [&outline](const Eigen::Matrix2Xd& curve) {
    double sum = 0;
    for (Eigen::Index k = 0; k < curve.cols(); ++k)
      sum += std::pow(HausdorffPointsToPolyline(curve.col(k), outline).a_to_b, 2);
    return std::sqrt(sum / static_cast<double>(curve.cols()));
  };
  const double smoothed = DistanceTo(r.cleaned, outline), kept = DistanceTo(raw.cleaned, outline);
  const double rms_smoothed = rms(r.cleaned), rms_kept = rms(raw.cleaned);
  std::printf(
      "star, 0.8 px of jitter, from the outline: smoothed %.2f px (rms %.2f), as drawn %.2f px "
      "(rms %.2f)\n",
      smoothed, rms_smoothed, kept, rms_kept);
  EXPECT_LT(rms_smoothed, 0.6 * rms_kept);
  EXPECT_LT(smoothed, 0.8 * kept);
  // The corners: the outline's points of extreme radius from its centroid (five tips, five inner
  // corners), each within 2 px (2.5 sigma) of the smoothed stroke; a smoother that rounds
  // corners misses the tips by 4-6 px here.
  const Eigen::Vector2d centre = outline.rowwise().mean();
  Eigen::Matrix2Xd corners(2, 10);
  for (int sector = 0; sector < 10; ++sector) {
    double best = sector % 2 ? 1e300 : -1e300;
    for (Eigen::Index k = 0; k < outline.cols(); ++k) {
      const Eigen::Vector2d d = outline.col(k) - centre;
      const double a = std::atan2(d.y(), d.x()) + kPi;  // [0, 2 pi]
      if (static_cast<int>(a / (2 * kPi) * 10) % 10 != sector) continue;
      const double radius = d.norm();
      if (sector % 2 ? radius < best : radius > best) {
        best = radius;
        corners.col(sector) = outline.col(k);
      }
    }
  }
  EXPECT_LE(HausdorffPointsToPolyline(corners, r.cleaned).a_to_b, 2.0);
}

TEST(StrokeRepair, ExactCurvesAndGridStaircasesAreNotSmoothed) {
  // An exact ellipse: no noise to smooth.
  AdmissibilityReport r = CheckAdmissibility(testing::Ellipse(3.0, 1.0, 500));
  ASSERT_TRUE(r.admissible);
  EXPECT_EQ(Count(r, StrokeRepair::Kind::kJitter), 0) << Describe(r);
  // A pixel outline, at any scale and offset (its straight runs fit exactly, and it is on a grid).
  const Eigen::Matrix2Xd star = Outline("star");
  const Eigen::Matrix2Xd scaled = testing::Transformed(star, 0.01, Eigen::Vector2d(0.005, -3.0));
  r = CheckAdmissibility(scaled);
  ASSERT_TRUE(r.admissible);
  EXPECT_EQ(Count(r, StrokeRepair::Kind::kJitter), 0) << Describe(r);
  // A mouse stroke is on the pixel grid too: its jitter is smoothed only when it is well above
  // the grid's staircase (jitter_quanta = 0.6 pixels by the estimate), unless the grid is not
  // counted.
  HandStrokeParams h;
  h.points = static_cast<int>(Perimeter(star));
  for (const double jitter : {0.3, 1.0}) {
    h.jitter = jitter;
    const Eigen::Matrix2Xd mouse = HandStroke(star, h).array().round().matrix();
    r = CheckAdmissibility(mouse);
    ASSERT_TRUE(r.admissible) << jitter << "\n" << Describe(r);
    EXPECT_EQ(Count(r, StrokeRepair::Kind::kJitter), jitter > 0.5 ? 1 : 0) << jitter << "\n"
                                                                           << Describe(r);
    AdmissibilityOptions no_grid;
    no_grid.repair.jitter_quanta = 0;
    r = CheckAdmissibility(mouse, no_grid);
    ASSERT_TRUE(r.admissible) << jitter;
    EXPECT_EQ(Count(r, StrokeRepair::Kind::kJitter), 1) << jitter << "\n" << Describe(r);
  }
  // Exact polygons with corners a few points apart: their edges' points lie exactly on the line
  // through their neighbours, or whole windows fit exactly; a few clicked corners are too few
  // points to tell noise by.
  for (const int per_edge : {3, 7, 8, 20}) {
    r = CheckAdmissibility(testing::Star(5, 1.0, 0.4, per_edge));
    ASSERT_TRUE(r.admissible) << per_edge;
    EXPECT_EQ(Count(r, StrokeRepair::Kind::kJitter), 0) << per_edge << "\n" << Describe(r);
  }
}

// A stroke and what it must be refused for.
void ExpectRefusedWithCrossing(const Eigen::Matrix2Xd& stroke, const std::string& what) {
  const AdmissibilityReport r = CheckAdmissibility(stroke);
  EXPECT_FALSE(r.admissible) << what << "\n" << Describe(r);
  EXPECT_FALSE(r.simple) << what;
  EXPECT_FALSE(r.crossings.empty()) << what << "\n" << Describe(r);
}

TEST(StrokeRepair, WhatTheUserMeantIsStillRefused) {
  const Eigen::Matrix2Xd star = Outline("star");
  const double diag = BoundingBoxDiagonal(star);
  // A figure-eight at the star's size, drawn by hand (jitter, an overshoot).
  Eigen::Matrix2Xd eight = testing::Transformed(testing::FigureEight(400), 0.45 * diag);
  HandStrokeParams h;
  h.jitter = 0.8;
  h.overshoot = 0.03;
  h.start = 0.1;
  ExpectRefusedWithCrossing(HandStroke(eight, h), "figure-eight");
  // The star traced twice round, by hand.
  Eigen::Matrix2Xd twice(2, 2 * star.cols());
  twice << star, star;
  HandStrokeParams t;
  t.points = 1200;
  t.jitter = 0.8;
  t.overshoot = 0.03;
  ExpectRefusedWithCrossing(HandStroke(twice, t), "double tracing");
  // A real loop 5 % of the size across drawn on a circle.
  const double r0 = 100.0;
  const double loop_radius = 0.025 * 2.0 * std::sqrt(2.0) * r0;  // 5 % of the diagonal across
  std::vector<Eigen::Vector2d> pts;
  for (int k = 0; k < 400; ++k) {
    const double a = 2 * kPi * k / 400;
    pts.emplace_back(r0 * std::cos(a), r0 * std::sin(a));
    if (k == 100) {
      for (int j = 1; j < 40; ++j) {
        const double b = -kPi / 2 - 2 * kPi * j / 40;  // clockwise: it crosses its entry
        pts.emplace_back(loop_radius * std::cos(b) - 2.0,
                         r0 + loop_radius + loop_radius * std::sin(b));
      }
    }
  }
  Eigen::Matrix2Xd looped(2, static_cast<Eigen::Index>(pts.size()));
  for (size_t k = 0; k < pts.size(); ++k) looped.col(static_cast<Eigen::Index>(k)) = pts[k];
  ExpectRefusedWithCrossing(looped, "a loop 5 % across");
  // A long gap stays a gap.
  HandStrokeParams open;
  open.undershoot = 0.2;
  open.jitter = 0.5;
  const AdmissibilityReport r = CheckAdmissibility(HandStroke(star, open));
  EXPECT_FALSE(r.admissible);
  EXPECT_FALSE(r.closed);
}

TEST(StrokeRepair, StrokesAreJoinedAcrossSmallGapsAndRefusedAcrossLargeOnes) {
  const Eigen::Matrix2Xd outline = Outline("whale");
  const Eigen::Index n = outline.cols();
  // Three strokes: [0, n/3), [n/3 + 2, 2n/3) drawn backwards, [2n/3 + 2, n): two small gaps.
  std::vector<Eigen::Vector2d> pts;
  const Eigen::Index a = n / 3, b = 2 * n / 3;
  for (Eigen::Index k = 0; k < a; ++k) pts.push_back(outline.col(k));
  for (Eigen::Index k = b - 1; k >= a + 2; --k) pts.push_back(outline.col(k));
  for (Eigen::Index k = b + 2; k < n; ++k) pts.push_back(outline.col(k));
  Eigen::Matrix2Xd stroke(2, static_cast<Eigen::Index>(pts.size()));
  for (size_t k = 0; k < pts.size(); ++k) stroke.col(static_cast<Eigen::Index>(k)) = pts[k];
  const std::vector<int> starts{static_cast<int>(a), static_cast<int>(a + (b - a - 2))};
  const AdmissibilityReport r = CheckAdmissibility(stroke, {}, starts);
  ASSERT_TRUE(r.admissible) << Describe(r);
  EXPECT_EQ(Count(r, StrokeRepair::Kind::kJoin), 2) << Describe(r);
  EXPECT_NEAR(Perimeter(r.cleaned) / Perimeter(outline), 1.0, 0.01);
  EXPECT_LT(DistanceTo(r.cleaned, outline), 1.0);  // chords across the two small gaps
  // Strictly, the lifted pen is an error that names the gap.
  const AdmissibilityReport strict = CheckAdmissibility(stroke, NoRepair(), starts);
  ASSERT_FALSE(strict.admissible);
  ASSERT_FALSE(strict.errors.empty());
  EXPECT_NE(strict.errors.front().find("pen lifted"), std::string::npos) << Describe(strict);
  // A gap of a third of the outline is not joined.
  std::vector<Eigen::Vector2d> far;
  for (Eigen::Index k = 0; k < a; ++k) far.push_back(outline.col(k));
  for (Eigen::Index k = b; k < n; ++k) far.push_back(outline.col(k));
  Eigen::Matrix2Xd apart(2, static_cast<Eigen::Index>(far.size()));
  for (size_t k = 0; k < far.size(); ++k) apart.col(static_cast<Eigen::Index>(k)) = far[k];
  const AdmissibilityReport refused = CheckAdmissibility(apart, {}, {static_cast<int>(a)});
  EXPECT_FALSE(refused.admissible);
  ASSERT_FALSE(refused.errors.empty());
  EXPECT_NE(refused.errors.front().find("between the end of stroke 1"), std::string::npos)
      << Describe(refused);
  // Bad stroke starts are an input error.
  EXPECT_THROW(CheckAdmissibility(stroke, {}, {0}), InputError);
  EXPECT_THROW(CheckAdmissibility(stroke, {}, {10, 5}), InputError);
  EXPECT_THROW(CheckAdmissibility(stroke, {}, {static_cast<int>(stroke.cols())}), InputError);
}

TEST(StrokeRepair, RepairsDoNotDependOnScaleOrPlacement) {
  HandStrokeParams h;
  h.overshoot = 0.04;
  h.jitter = 0.8;
  h.hesitation_at = 0.4;
  h.spike = 3.0;
  h.seed = 7;
  const Eigen::Matrix2Xd stroke = HandStroke(Outline("dog"), h);
  const AdmissibilityReport base = CheckAdmissibility(stroke);
  ASSERT_TRUE(base.admissible) << Describe(base);
  for (const double scale : {1e-4, 1e3}) {
    const Eigen::Vector2d offset(1e3 * scale, -5e2 * scale);
    const AdmissibilityReport r = CheckAdmissibility(testing::Transformed(stroke, scale, offset));
    ASSERT_TRUE(r.admissible) << scale;
    ASSERT_EQ(r.repairs.size(), base.repairs.size()) << scale;
    for (size_t k = 0; k < r.repairs.size(); ++k) {
      EXPECT_EQ(r.repairs[k].kind, base.repairs[k].kind);
      EXPECT_EQ(r.repairs[k].first, base.repairs[k].first);
      EXPECT_NEAR(r.repairs[k].size / scale, base.repairs[k].size, 1e-6 * base.repairs[k].size);
    }
    ASSERT_EQ(r.cleaned.cols(), base.cleaned.cols());
    const Eigen::Matrix2Xd back = (r.cleaned.colwise() - offset) / scale;
    EXPECT_LT((back - base.cleaned).cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST(StrokeRepair, NoRepairIsTodaysStrictCheck) {
  HandStrokeParams h;
  h.overshoot = 0.04;
  h.jitter = 0.8;
  const Eigen::Matrix2Xd stroke = HandStroke(Outline("star"), h);
  const AdmissibilityReport strict = CheckAdmissibility(stroke, NoRepair());
  EXPECT_FALSE(strict.admissible);
  EXPECT_TRUE(strict.repairs.empty());
  EXPECT_FALSE(strict.crossings.empty());
}

TEST(StrokeRepair, InvalidOptionsAreRefused) {
  StrokeRepairOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.closing_fraction = 0.5;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("closing_fraction"), std::string::npos);
  AdmissibilityOptions a;
  a.repair.loop_area = -1;
  EXPECT_THROW(CheckAdmissibility(testing::Circle(1.0, 50), a), InputError);
  for (const double bad : {-1.0, 0.06, std::nan("")}) {
    StrokeRepairOptions j;
    j.jitter_min = bad;
    EXPECT_FALSE(j.IsValid(&why)) << bad;
    EXPECT_NE(why.find("jitter_min"), std::string::npos);
  }
  StrokeRepairOptions q;
  q.jitter_quanta = 101;
  EXPECT_FALSE(q.IsValid(&why));
  EXPECT_NE(why.find("jitter_quanta"), std::string::npos);
}

TEST(SketchJson, StrokesAreRead) {
  const Sketch s = ReadSketchText(
      "{\"strokes\": [[[0, 0], [1, 0], [1, 1]],\n [[1, 1], [0, 1]],\n [[0, 0.5], [0, 0.1]]]}",
      "strokes.json");
  EXPECT_EQ(s.points.cols(), 6);  // the repeated (1, 1) is dropped
  EXPECT_EQ(s.stroke_starts, (std::vector<int>{3, 4}));
  try {
    ReadSketchText("{\"strokes\": [[[0, 0], [1, 0]],\n []]}", "empty.json");
    ADD_FAILURE() << "an empty stroke was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("empty.json:2: stroke 2 is empty"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(ReadSketchText("{\"points\": [[0, 0]], \"strokes\": [[[0, 0]]]}", "both.json"),
               InputError);
  EXPECT_THROW(ReadSketchText("{\"strokes\": [[0, 0], [1, 0]]}", "flat.json"), InputError);
  EXPECT_THROW(ReadSketchText("{\"strokes\": 3}", "scalar.json"), InputError);
}

TEST(StrokeRepairFit, HandStrokesFitAsWellAsTheCleanOutline) {
  // The default fit of a hand-drawn stroke (a sample every pixel, at uneven gaps: sparser samples
  // miss the sharp tips a fit is judged on; 4 % overshoot, a hesitation, a 3 px spike) against
  // the clean outline: within 10 % or 0.002 of the diagonal of the clean outline's own fit. At
  // 0.8 and 1 px of jitter on the star this needs the jitter smoothed: as drawn, the fit follows
  // the jitter (0.0035 and 0.0047) and its cycle reads as too short for the jittery stroke
  // (verdict poor).
  struct Case {
    const char* name;
    double jitter;
  };
  std::map<std::string, double> clean_h;
  for (const Case c :
       {Case{"star", 0.4}, Case{"star", 0.8}, Case{"star", 1.0}, Case{"whale", 0.4}}) {
    const std::string name = c.name;
    const Eigen::Matrix2Xd outline = Outline(name);
    const Eigen::Matrix2Xd stroke = HandStroke(outline, FitStudyHandStroke(outline, c.jitter, 5));
    FitOptions options;
    options.seed = 0;
    if (!clean_h.count(name)) {  // the clean outline's own fit, once per shape
      const Model clean = Fit(SurfaceSketch::Prepare(outline), options, nullptr);
      clean_h[name] = EvaluateCycle(clean, outline).hausdorff_normalised;
    }
    const double h_clean = clean_h[name];
    FitSummary stroke_summary;
    const Model drawn = Fit(SurfaceSketch::Prepare(stroke), options, &stroke_summary);
    const double h_drawn = EvaluateCycle(drawn, outline).hausdorff_normalised;
    std::printf(
        "%s, %.1f px of jitter: H / diagonal against the clean outline: its own fit %.4f, the "
        "hand stroke's %.4f\n",
        name.c_str(), c.jitter, h_clean, h_drawn);
    EXPECT_LE(h_drawn, std::max(1.1 * h_clean, h_clean + 0.002)) << name << " " << c.jitter;
    EXPECT_EQ(stroke_summary.verdict, FitVerdict::kGood) << name << " " << c.jitter;
  }
}

// A hand-drawn oak leaf (0.4 px of jitter) whose first attempt ends, on the AVX-512 kernels'
// arithmetic, at a network that is not invertible in double precision on the cycle.
Eigen::Matrix2Xd OakLeafWithAnUnusableFirstAttempt() {
  const Eigen::Matrix2Xd outline = Outline("oak-leaf");
  return HandStroke(outline, FitStudyHandStroke(outline, 0.4, 5));
}

TEST(StrokeRepairFit, AnUnusableFirstAttemptGoesOnToTheFallbacks) {
  // Fit used to throw from that attempt's evaluation before any fallback ran. Now the longer
  // finish is skipped (nothing to finish) and the next schedule starts; it is stopped as soon as
  // it does, to keep the test short.
  if (BestInnKernels() != InnKernels::kAvx512) GTEST_SKIP() << "the case needs the AVX-512 kernels";
  FitOptions options;
  options.seed = 0;
  options.max_time_in_seconds = 600;
  bool first_ended = false, second_started = false;
  options.progress = [&](const FitIteration& row) {
    const bool first_stage = row.stage.rfind("stage 1/", 0) == 0;
    if (first_ended && first_stage) second_started = true;
    first_ended |= !first_stage && row.stage.rfind("stage 10/10", 0) == 0;
    return second_started ? CallbackReturn::kStop : CallbackReturn::kContinue;
  };
  FitSummary summary;
  const SurfaceSketch sketch = SurfaceSketch::Prepare(OakLeafWithAnUnusableFirstAttempt());
  ASSERT_NO_THROW(Fit(sketch, options, &summary));
  if (summary.message.rfind("no usable result: ", 0) != 0) {
    GTEST_SKIP() << "this build's first attempt is usable: the case is not reached\n"
                 << summary.message;
  }
  EXPECT_TRUE(second_started);
  EXPECT_EQ(summary.termination, FitTermination::kFailure);
  EXPECT_FALSE(summary.IsSolutionUsable());
  EXPECT_NE(summary.message.find("not invertible in double precision"), std::string::npos)
      << summary.message;
  EXPECT_NE(summary.message.find("fallbacks: longer finish skipped (no usable result to finish); "
                                 "spaced correspondence"),
            std::string::npos)
      << summary.message;
}

class StrokeRepairCli : public testing::CliTest {};

TEST_F(StrokeRepairCli, ValidateRepairsAndNoRepairRefuses) {
  HandStrokeParams h;
  h.overshoot = 0.04;
  h.jitter = 0.8;
  h.hesitation_at = 0.5;
  const std::string path = Path("hand.csv");
  WriteSketchCsv(HandStroke(Outline("star"), h), path);
  const auto repaired = Run("validate '" + path + "' --json");
  ASSERT_EQ(repaired.code, 0) << repaired.out << repaired.err;
  const nlohmann::json j = nlohmann::json::parse(repaired.out);
  ASSERT_TRUE(j.contains("repairs"));
  bool overshoot = false;
  for (const auto& r : j["repairs"]) {
    overshoot = overshoot || r["kind"] == "overshoot";
    EXPECT_EQ(r["point"].size(), 2u);
    EXPECT_TRUE(r["size"].is_number());
    EXPECT_FALSE(r["description"].get<std::string>().empty());
  }
  EXPECT_TRUE(overshoot) << repaired.out;
  // 0.8 px of jitter, not on the pixel grid: smoothed, and reported once.
  EXPECT_EQ(std::count_if(j["repairs"].begin(), j["repairs"].end(),
                          [](const nlohmann::json& r) { return r["kind"] == "jitter"; }),
            1)
      << repaired.out;
  const auto unsmoothed = Run("validate '" + path + "' --json --no-smooth-jitter");
  ASSERT_EQ(unsmoothed.code, 0) << unsmoothed.out << unsmoothed.err;
  EXPECT_EQ(unsmoothed.out.find("\"jitter\""), std::string::npos) << unsmoothed.out;
  EXPECT_EQ(Run("validate '" + path + "' --repair-jitter-min 0.5").code, 2);
  const auto strict = Run("validate '" + path + "' --no-repair");
  EXPECT_EQ(strict.code, 3) << strict.out;
  EXPECT_NE(strict.out.find("not simple"), std::string::npos) << strict.out;
  // Thresholds set to zero turn the loop repair off: the jitter loops stay crossings.
  const auto tight = Run("validate '" + path + "' --repair-loop-span 0 --repair-loop-area 0");
  EXPECT_EQ(tight.code, 3) << tight.out;
  EXPECT_NE(tight.out.find("not simple"), std::string::npos) << tight.out;
  EXPECT_EQ(Run("validate '" + path + "' --repair-closing 0.5").code, 2);
}

TEST_F(StrokeRepairCli, FitTakesAStrokesFile) {
  // The star in three strokes, the middle one drawn backwards, with small gaps.
  const Eigen::Matrix2Xd star = Outline("star");
  const Eigen::Index n = star.cols(), a = n / 3, b = 2 * n / 3;
  auto row = [&star](Eigen::Index k) {
    return "[" + std::to_string(star(0, k)) + ", " + std::to_string(star(1, k)) + "]";
  };
  std::string json = "{\"strokes\": [[";
  for (Eigen::Index k = 0; k < a; ++k) json += (k ? ", " : "") + row(k);
  json += "], [";
  for (Eigen::Index k = b - 1; k >= a + 2; --k) json += (k != b - 1 ? ", " : "") + row(k);
  json += "], [";
  for (Eigen::Index k = b + 2; k < n; ++k) json += (k != b + 2 ? ", " : "") + row(k);
  json += "]]}";
  const std::string path = Path("strokes.json");
  std::ofstream(path) << json;
  const std::string model = Path("model.json");
  const auto fit = Run("fit '" + path + "' -o '" + model + "' --max-time 600 --threads 1");
  ASSERT_EQ(fit.code, 0) << fit.err;
  EXPECT_NE(fit.err.find("joined stroke 2 (reversed)"), std::string::npos) << fit.err;
  EXPECT_TRUE(std::filesystem::exists(model));
  const auto eval = Run("eval '" + model + "' '" + kSilhouettes + "star.csv' --json");
  ASSERT_EQ(eval.code, 0) << eval.err;
  EXPECT_LT(nlohmann::json::parse(eval.out)["hausdorff_normalised"].get<double>(), 0.01);
  // Strictly, the lifted pen is refused, naming the gap.
  const auto strict = Run("validate '" + path + "' --no-repair");
  EXPECT_EQ(strict.code, 3);
  EXPECT_NE(strict.out.find("pen lifted"), std::string::npos) << strict.out;
}

TEST_F(StrokeRepairCli, AFitWithNoUsableResultFailsCleanly) {
  // The oak leaf above, without fallbacks: `sddt fit` used to print "sddt: error: the image of
  // the circle is unusable ..." and write no summary; it is a failed fit now, with its summary and
  // the reason, and no model.
  if (!IsSupported(InnKernels::kAvx512)) GTEST_SKIP() << "the case needs the AVX-512 kernels";
  const std::string stroke = Path("oak-hand.csv"), model = Path("model.json"),
                    summary = Path("summary.json");
  WriteSketchCsv(OakLeafWithAnUnusableFirstAttempt(), stroke);
  const auto fit = Run("fit '" + stroke + "' -o '" + model + "' --summary '" + summary +
                           "' --no-fallback --threads 1 --max-time 600 -q",
                       "SDDT_INN_KERNELS=avx512");
  if (fit.code == 0) {
    GTEST_SKIP() << "this build's first attempt is usable: the case is not reached\n" << fit.err;
  }
  EXPECT_EQ(fit.code, 1) << fit.err;
  EXPECT_NE(fit.err.find("the fit failed; no model was written"), std::string::npos) << fit.err;
  EXPECT_EQ(fit.err.find("sddt: error:"), std::string::npos) << fit.err;
  EXPECT_FALSE(std::filesystem::exists(model));
  ASSERT_TRUE(std::filesystem::exists(summary)) << fit.err;
  std::ifstream in(summary);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["termination"], "FAILURE");
  const std::string message = j["message"];
  EXPECT_EQ(message.rfind("no usable result: ", 0), 0u) << message;
  EXPECT_NE(message.find("not invertible in double precision"), std::string::npos) << message;
}

}  // namespace
}  // namespace sddt
