#include "sddt/floquet.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "sddt/error.hpp"

namespace sddt {
namespace {

// State of the combined system: the point u and the 3x3 monodromy M, column-major.
using Combined = Eigen::Matrix<double, 3, 4>;

Eigen::Vector3d SortedDescending(Eigen::Vector3d v) {
  std::sort(v.data(), v.data() + 3, [](double a, double b) { return a > b; });
  return v;
}

}  // namespace

bool FloquetOptions::IsValid(std::string* why) const {
  std::string reason;
  if (steps_per_period < 10) {
    reason = "steps_per_period must be at least 10";
  }
  if (why != nullptr) *why = reason;
  return reason.empty();
}

FloquetReport ComputeFloquet(const Policy& policy, double tolerance,
                             const FloquetOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("Floquet options: " + why);
  if (!std::isfinite(tolerance) || !(tolerance > 0.0)) {
    throw InputError("Floquet: tolerance must be a positive number");
  }
  const BaseSystemParams& base = policy.base().params();
  FloquetReport report;
  report.period = policy.Period();
  report.tolerance = tolerance;
  report.exponent_tolerance = tolerance * std::max({1.0, 2.0 * base.mu, base.alpha});

  PolicyWorkspace ws = policy.MakeWorkspace();
  const auto rhs = [&](const Combined& state) {
    Eigen::Matrix3d Df;
    Combined d;
    d.col(0) = policy.NormalisedVelocity(state.col(0), ws, &Df);
    d.rightCols<3>() = Df * state.rightCols<3>();
    return d;
  };

  // Start on the learned cycle: F of the base cycle point at phase 0, on the surface.
  const Eigen::Matrix2Xd start = policy.inn().Forward(policy.base().SampleCycle(1));
  Combined state;
  state.col(0) = Eigen::Vector3d(start(0, 0), 0.0, start(1, 0));
  state.rightCols<3>().setIdentity();
  const Eigen::Vector3d u0 = state.col(0);
  const int n = options.steps_per_period;
  const double dt = report.period / n;
  for (int i = 0; i < n; ++i) {
    const Combined k1 = rhs(state);
    const Combined k2 = rhs(state + 0.5 * dt * k1);
    const Combined k3 = rhs(state + 0.5 * dt * k2);
    const Combined k4 = rhs(state + dt * k3);
    state += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  if (!state.allFinite()) {
    throw Error("Floquet: the variational equation became non-finite over one period");
  }
  report.closure_error = (state.col(0) - u0).norm();

  const Eigen::Matrix3d M = state.rightCols<3>();
  const Eigen::EigenSolver<Eigen::Matrix3d> solver(M, /*computeEigenvectors=*/false);
  if (solver.info() != Eigen::Success) throw Error("Floquet: eigenvalues of M did not converge");
  report.numerical = SortedDescending(solver.eigenvalues().cwiseAbs());
  // A finite but huge M (a network that stretches the flow by 1e150 over one period) can still
  // give eigenvalues that overflow; and an inf or NaN is never reported.
  if (!report.numerical.allFinite() || !std::isfinite(report.closure_error)) {
    throw Error("Floquet: the multipliers overflow (the monodromy matrix reaches " +
                ShortestNumber(M.cwiseAbs().maxCoeff()) +
                " over one period): the learned flow is far from the base system's");
  }
  const FloquetMultipliers analytic = policy.base().AnalyticMultipliers();
  report.analytic =
      SortedDescending(Eigen::Vector3d(analytic.tangential, analytic.radial, analytic.normal));
  // Exponents; a zero modulus is clamped so the error stays finite (and huge).
  const double T = report.period;
  for (int i = 0; i < 3; ++i) {
    report.numerical_exponents[i] = std::log(std::max(report.numerical[i], 1e-300)) / T;
    report.analytic_exponents[i] = std::log(report.analytic[i]) / T;
  }
  report.max_abs_error = (report.numerical - report.analytic).cwiseAbs().maxCoeff();
  report.max_exponent_error =
      (report.numerical_exponents - report.analytic_exponents).cwiseAbs().maxCoeff();
  report.consistent = report.max_abs_error <= report.tolerance &&
                      report.max_exponent_error <= report.exponent_tolerance;
  return report;
}

std::string FloquetReport::ToText() const {
  std::ostringstream out;
  out << std::setprecision(6);
  out << "Floquet multipliers of the learned cycle (period " << period << "):\n";
  out << "                numerical        analytic         exponent num     exponent analytic\n";
  for (int i = 0; i < 3; ++i) {
    out << "  m" << i << "  " << std::scientific << std::setw(16) << numerical[i] << " "
        << std::setw(16) << analytic[i] << " " << std::setw(16) << numerical_exponents[i] << " "
        << std::setw(16) << analytic_exponents[i] << "\n";
  }
  out << std::defaultfloat;
  out << "  max multiplier error " << max_abs_error << " (tolerance " << tolerance
      << "), max exponent error " << max_exponent_error << " (tolerance " << exponent_tolerance
      << "), cycle closure error " << closure_error << "\n";
  out << "  verdict: "
      << (consistent ? "consistent (orbitally asymptotically stable, as the base system)"
                     : "INCONSISTENT: the numerical multipliers disagree with the base system")
      << "\n";
  return out.str();
}

}  // namespace sddt
