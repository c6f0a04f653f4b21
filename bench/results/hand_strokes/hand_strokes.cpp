// The study behind README.md here: hand strokes made from the dataset outlines (the tests'
// HandStroke: a sample every pixel at uneven gaps, 4 % overshoot, a hesitation, a 3 px spike,
// Gaussian jitter of 0.4, 0.8 and 1 px), checked and fitted by the default pipeline (seed 0),
// each fit's H measured against the clean outline and compared with the clean outline's own fit.
//   MODE clean: which outlines the repair touches; dist: the strokes' distance to the outline
//   smoothed and as drawn; fit: also the fits (RAW=1: also the 0.8 px stroke fitted as drawn,
//   --no-smooth-jitter). WORST=1 prints where the smoothed stroke is farthest from the outline.
// Built against a release build from the source root:
//   g++ -O2 -std=c++17 -Iinclude/core -Iinclude/geometry -Iinclude/fit -Itests \
//     -I/usr/include/eigen3 bench/results/hand_strokes/hand_strokes.cpp tests/testing/shapes.cpp \
//     -o hand_strokes -Lbuild/solvers -Lbuild/geometry -Lbuild/src/core -lsddt_fit \
//     -lsddt_geometry -lsddt_core -Wl,-rpath,$PWD/build/solvers:$PWD/build/geometry:$PWD/build/src/core
//   RAW=1 ./hand_strokes fit [SHAPE ...]   (all of datasets/silhouettes/manifest.csv by default)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>
#include <Eigen/Dense>
#include "sddt/admissibility.hpp"
#include "sddt/evaluation.hpp"
#include "sddt/fit.hpp"
#include "sddt/sketch.hpp"
#include "testing/shapes.hpp"
using namespace sddt;
using Eigen::Matrix2Xd; using Eigen::Vector2d;
double One(const Matrix2Xd& p, const Matrix2Xd& c) {
  double m = 0; const Eigen::Index n = c.cols();
  for (Eigen::Index i = 0; i < p.cols(); ++i) { double best = 1e300;
    for (Eigen::Index k = 0; k < n; ++k) { Vector2d A = c.col(k), B = c.col((k + 1) % n), d = B - A;
      double t = d.squaredNorm() > 0 ? std::clamp((p.col(i) - A).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0;
      best = std::min(best, (A + t * d - p.col(i)).squaredNorm()); }
    m = std::max(m, best); }
  return std::sqrt(m);
}
double Hd(const Matrix2Xd& a, const Matrix2Xd& b) { return std::max(One(a, b), One(b, a)); }
double Perim(const Matrix2Xd& p) { double L = 0; for (Eigen::Index k = 0; k < p.cols(); ++k) L += (p.col((k+1)%p.cols()) - p.col(k)).norm(); return L; }
int main(int argc, char** argv) {
  std::string dir = "datasets/silhouettes/";  // run from the source root
  std::string mode = argv[1];
  std::vector<std::string> names;
  if (argc > 2) for (int k = 2; k < argc; ++k) names.push_back(argv[k]);
  else { std::ifstream in(dir + "manifest.csv"); std::string line; std::getline(in, line);
    while (std::getline(in, line)) if (!line.empty()) names.push_back(line.substr(0, line.find(','))); }
  for (const auto& name : names) {
    Matrix2Xd outline = ReadSketch(dir + name + ".csv").points;
    double diag = (outline.rowwise().maxCoeff() - outline.rowwise().minCoeff()).norm();
    AdmissibilityReport clean = CheckAdmissibility(outline);
    int jit = 0; for (auto& r : clean.repairs) if (r.kind == StrokeRepair::Kind::kJitter) ++jit;
    if (mode == "clean") { std::printf("%-16s diag %4.0f admissible %d repairs %zu jitter %d\n", name.c_str(), diag, clean.admissible, clean.repairs.size(), jit); continue; }
    double hc = 0;
    bool fit = mode == "fit";
    if (fit) { FitOptions o; o.seed = 0; FitSummary su; Model m = Fit(SurfaceSketch::Prepare(outline), o, &su);
      hc = EvaluateCycle(m, outline).hausdorff_normalised; }
    std::printf("%s diag %.0f clean fit %.4f limit %.4f\n", name.c_str(), diag, hc, std::max(1.1*hc, hc+0.002));
    for (double j : {0.4, 0.8, 1.0}) {
      testing::HandStrokeParams h; h.points = (int)Perim(outline); h.start = 0.2; h.seed = 5; h.overshoot = 0.04;
      h.jitter = j; h.hesitation_at = 0.3; h.spike = 3.0;
      Matrix2Xd stroke = testing::HandStroke(outline, h);
      AdmissibilityOptions off; off.repair.smooth_jitter = false;
      AdmissibilityReport a = CheckAdmissibility(stroke), b = CheckAdmissibility(stroke, off);
      double sig = -1; for (auto& r : a.repairs) if (r.kind == StrokeRepair::Kind::kJitter) sig = r.size;
      std::printf("  jitter %.1f: admissible %d/%d sigma^ %.3f dist smoothed %.2f raw %.2f px", j, a.admissible, b.admissible, sig,
        a.admissible ? Hd(a.cleaned, outline) : -1, b.admissible ? Hd(b.cleaned, outline) : -1);
      if (getenv("WORST") && a.admissible) {
        auto top = [](const Matrix2Xd& p, const Matrix2Xd& c, const char* tag) {
          const Eigen::Index n = c.cols(); double m = 0; int at = -1;
          for (Eigen::Index i = 0; i < p.cols(); ++i) { double best = 1e300;
            for (Eigen::Index k = 0; k < n; ++k) { Vector2d A = c.col(k), B = c.col((k + 1) % n), d = B - A;
              double t = d.squaredNorm() > 0 ? std::clamp((p.col(i) - A).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0;
              best = std::min(best, (A + t * d - p.col(i)).squaredNorm()); }
            if (best > m) { m = best; at = (int)i; } }
          std::printf(" [%s %.2f at (%.1f,%.1f)]", tag, std::sqrt(m), p(0, at), p(1, at)); };
        top(a.cleaned, outline, "curve->outline"); top(outline, a.cleaned, "outline->curve");
      }
      if (fit && a.admissible) {
        FitOptions o; o.seed = 0; FitSummary s1;
        Model m1 = Fit(SurfaceSketch::Prepare(stroke), o, &s1);
        double h1 = EvaluateCycle(m1, outline).hausdorff_normalised;
        std::printf("  fit %.4f (%s) %s", h1, ToString(s1.verdict), h1 <= std::max(1.1*hc, hc+0.002) ? "MET" : "missed");
        if (getenv("RAW") && std::abs(j - 0.8) < 1e-9) {
          FitOptions o2; o2.seed = 0; FitSummary s2;
          Model m2 = Fit(SurfaceSketch::Prepare(stroke, Eigen::Isometry3d::Identity(), off), o2, &s2);
          double h2 = EvaluateCycle(m2, outline).hausdorff_normalised;
          std::printf("  raw-fit %.4f (%s) %s", h2, ToString(s2.verdict), h2 <= std::max(1.1*hc, hc+0.002) ? "MET" : "missed");
        }
      }
      std::printf("\n"); std::fflush(stdout);
    }
  }
}
