// Hand strokes from the dataset outlines over several noise draws: the fit of each stroke (the
// tests' HandStroke: a sample every pixel at uneven gaps, 4 % overshoot, a hesitation, a 3 px
// spike, Gaussian jitter) by the default pipeline (seed 0, one thread), its H against the clean
// outline, beside the clean outline's own fit. One line per fit:
//   SHAPE clean H_CLEAN limit LIMIT
//   SHAPE jitter J draw SEED H VERDICT
// Built against a release build from the source root by run.sh beside this file.
//   ./hand_stroke_draws DRAWS JITTER[,JITTER...] [SHAPE ...]   (every manifest shape by default)
#include <algorithm>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "sddt/evaluation.hpp"
#include "sddt/fit.hpp"
#include "sddt/sketch.hpp"
#include "testing/shapes.hpp"

using namespace sddt;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s DRAWS JITTER[,JITTER...] [SHAPE ...]\n", argv[0]);
    return 2;
  }
  const int draws = std::atoi(argv[1]);
  std::vector<double> jitters;
  {
    std::stringstream list(argv[2]);
    for (std::string item; std::getline(list, item, ',');) jitters.push_back(std::atof(item.c_str()));
  }
  const std::string dir = "datasets/silhouettes/";  // run from the source root
  std::vector<std::string> names(argv + 3, argv + argc);
  if (names.empty()) names = testing::ManifestNames(dir);
  for (const std::string& name : names) {
    const Eigen::Matrix2Xd outline = ReadSketch(dir + name + ".csv").points;
    FitOptions options;
    options.seed = 0;
    const Model clean = Fit(SurfaceSketch::Prepare(outline), options, nullptr);
    const double h_clean = EvaluateCycle(clean, outline).hausdorff_normalised;
    std::printf("%s clean %.6f limit %.6f\n", name.c_str(), h_clean,
                std::max(1.1 * h_clean, h_clean + 0.002));
    std::fflush(stdout);
    for (const double jitter : jitters) {
      for (int draw = 0; draw < draws; ++draw) {
        // Draw 0 is the earlier study's (seed 5).
        const testing::HandStrokeParams h =
            testing::FitStudyHandStroke(outline, jitter, static_cast<unsigned>(5 + draw));
        const Eigen::Matrix2Xd stroke = testing::HandStroke(outline, h);
        FitSummary summary;
        try {
          const Model drawn = Fit(SurfaceSketch::Prepare(stroke), options, &summary);
          std::printf("%s jitter %.2f draw %d %.6f %s\n", name.c_str(), jitter,
                      static_cast<int>(h.seed), EvaluateCycle(drawn, outline).hausdorff_normalised,
                      ToString(summary.verdict));
        } catch (const std::exception& e) {
          std::printf("%s jitter %.2f draw %d refused: %s\n", name.c_str(), jitter,
                      static_cast<int>(h.seed), e.what());
        }
        std::fflush(stdout);
      }
    }
  }
}
