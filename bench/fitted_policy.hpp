#pragma once
// The dataset's silhouettes fitted by the default pipeline (seed 0), for the benchmarks that time
// fitted models. Read from the source tree: SDDT_SOURCE_DIR is set by bench/CMakeLists.txt.
#include <map>
#include <string>

#include "sddt/fit.hpp"
#include "sddt/policy.hpp"
#include "sddt/sketch.hpp"

namespace sddt_bench {

// datasets/silhouettes/SHAPE.csv fitted once per shape and process (throws what Fit throws).
inline const sddt::Policy& FittedPolicy(const std::string& shape) {
  static std::map<std::string, sddt::Policy> policies;
  auto found = policies.find(shape);
  if (found == policies.end()) {
    const std::string path = std::string(SDDT_SOURCE_DIR) + "/datasets/silhouettes/" + shape + ".csv";
    sddt::FitOptions options;
    options.seed = 0;
    sddt::FitSummary summary;
    const sddt::Model model =
        sddt::Fit(sddt::SurfaceSketch::Prepare(sddt::ReadSketch(path).points), options, &summary);
    found = policies.emplace(shape, sddt::Policy(model)).first;
  }
  return found->second;
}

}  // namespace sddt_bench
