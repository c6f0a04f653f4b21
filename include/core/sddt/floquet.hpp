#pragma once
// Stability certificate of a learned policy: the Floquet multipliers of its limit cycle, from the
// monodromy matrix of the variational equation over one period. F is a diffeomorphism, so the
// learned cycle is conjugate to the base cycle and its multipliers must equal the base system's
// analytic ones; a model whose numbers disagree is flagged.
#include <string>

#include <Eigen/Core>

#include "sddt/policy.hpp"

namespace sddt {

struct FloquetOptions {
  int steps_per_period = 4000;  // fixed RK4 steps over one period
  bool IsValid(std::string* why) const;
};

struct FloquetReport {
  double period = 0.0;
  // Moduli of the monodromy eigenvalues, sorted descending, and the analytic values
  // (1, exp(-2 mu T), exp(-alpha T)) sorted the same way.
  Eigen::Vector3d numerical = Eigen::Vector3d::Constant(-1.0);
  Eigen::Vector3d analytic = Eigen::Vector3d::Constant(-1.0);
  // Characteristic exponents log|m| / T of both (the analytic ones are 0, -2 mu, -alpha).
  Eigen::Vector3d numerical_exponents = Eigen::Vector3d::Zero();
  Eigen::Vector3d analytic_exponents = Eigen::Vector3d::Zero();
  double max_abs_error = -1.0;       // max |numerical - analytic| of the multipliers
  double max_exponent_error = -1.0;  // max |numerical - analytic| of the exponents
  double closure_error = -1.0;       // |x(T) - x(0)| of the integrated cycle (normalised units)
  double tolerance = 0.0;            // on the multipliers
  double exponent_tolerance = 0.0;   // tolerance * max(1, 2 mu, alpha), on the exponents
  // Both errors within their tolerances. Starts false, so an unfilled report cannot pass.
  bool consistent = false;

  std::string ToText() const;
};

// Integrates the learned cycle from F(base cycle point at phase 0) together with
// dM/dt = Df(x(t)) M, M(0) = I, over one period in normalised coordinates (the affine
// normalisation does not change multipliers), with the policy's exact Jacobian Df.
// The multipliers of tiny modulus (exp(-4 pi mu) ~ 3.5e-6 for mu = 1) are compared absolutely,
// so their exponents are the meaningful check of the rates; both are reported.
FloquetReport ComputeFloquet(const Policy& policy, double tolerance = 1e-4,
                             const FloquetOptions& options = FloquetOptions());

}  // namespace sddt
