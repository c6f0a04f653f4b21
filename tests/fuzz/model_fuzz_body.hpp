#pragma once
// The body of the fuzz_model target, shared with the corpus replay test (model_io_test.cpp).
// Contract: the model reader either returns a valid model or throws sddt::Error; a valid model
// writes back to the same text; and everything a loaded model computes (its policy, learned cycle,
// velocities, a short rollout, the Floquet certificate, the adaptive image of its base circle) is
// either finite or an sddt::Error. Any other exception escapes and is a crash, and so is a NaN.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <Eigen/Core>

#include "sddt/error.hpp"
#include "sddt/floquet.hpp"
#include "sddt/inn.hpp"
#include "sddt/model.hpp"
#include "sddt/policy.hpp"
#include "sddt/rollout.hpp"

namespace sddt::fuzz {

inline void CheckModel(bool condition) {
  if (!condition) std::abort();
}

inline void FuzzModel(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  Model model;
  try {
    model = ModelFromJsonString(text, "fuzz.json");
  } catch (const Error&) {
    return;
  }
  std::string why;
  CheckModel(model.IsValid(&why));
  // What was read is what is written, and reads back to the same text.
  const std::string written = ModelToJsonString(model);
  CheckModel(ModelToJsonString(ModelFromJsonString(written, "written.json")) == written);
  // Every use below is bounded: the fuzzer keeps the networks small.
  if (model.parameters.size() > 4096) return;
  try {
    const Policy policy(model);
    const Eigen::Matrix2Xd cycle = policy.LimitCycle(32);
    CheckModel(cycle.allFinite());
    PolicyWorkspace ws = policy.MakeWorkspace();
    const Eigen::Vector3d p(cycle(0, 0), 0.1 * model.normalisation.scale, cycle(1, 0));
    Eigen::Matrix3d J;
    (void)policy.Velocity(p, ws, &J);  // noexcept: any value, no crash
    CheckModel(policy.Velocity(Eigen::Matrix3Xd(p)).allFinite());
    RolloutOptions options;
    options.duration = 0.25 * policy.Period();
    options.dt = options.duration / 16;
    for (const Trajectory& t : Rollout(policy, Eigen::Matrix3Xd(p), options))
      CheckModel(t.x.allFinite());
    FloquetOptions floquet;
    floquet.steps_per_period = 64;
    const FloquetReport report = ComputeFloquet(policy, 1e-4, floquet);
    CheckModel(report.numerical.allFinite() && std::isfinite(report.closure_error));
  } catch (const Error&) {
  }
  try {
    CouplingInn inn(model.architecture);
    inn.set_parameters(model.parameters);
    CheckModel(SampleImageOfCircle(inn, model.base.centre, model.base.radius, 1e-3, 64, 4096)
                   .allFinite());
  } catch (const Error&) {
  }
}

}  // namespace sddt::fuzz
