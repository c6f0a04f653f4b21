// The minimax finish's dual (minimax_finish.hpp) with NLopt: MMA, CCSA-Q or SLSQP on |live|
// variables in [0, 1] with the one inequality sum mu <= 1.
#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "minimax_finish.hpp"
#include "nlopt/nlopt_backend.hpp"
#include "sddt/error.hpp"

namespace sddt::solvers {
namespace {

struct QpData {
  const SimplexQp* qp = nullptr;
  int evaluations = 0;
};

double QpObjective(unsigned n, const double* x, double* grad, void* opaque) {
  auto* data = static_cast<QpData*>(opaque);
  const Eigen::Map<const Eigen::VectorXd> mu(x, n);
  const Eigen::VectorXd h_mu = data->qp->hessian * mu;
  if (grad) Eigen::Map<Eigen::VectorXd>(grad, n) = h_mu - data->qp->linear;
  ++data->evaluations;
  const double value = 0.5 * mu.dot(h_mu) - data->qp->linear.dot(mu);
  return std::isfinite(value) ? value : HUGE_VAL;
}

double SumConstraint(unsigned n, const double* x, double* grad, void*) {
  if (grad) std::fill(grad, grad + n, 1.0);
  double total = 0.0;
  for (unsigned j = 0; j < n; ++j) total += x[j];
  return total - 1.0;
}

class NloptSimplexQpSolver : public SimplexQpSolver {
 public:
  explicit NloptSimplexQpSolver(std::string algorithm) : algorithm_(std::move(algorithm)) {
    if (algorithm_ == "mma") {
      id_ = nlopt::LD_MMA;
    } else if (algorithm_ == "ccsaq") {
      id_ = nlopt::LD_CCSAQ;
    } else if (algorithm_ == "slsqp") {
      id_ = nlopt::LD_SLSQP;
    } else {
      throw InputError("fit: unknown NLopt algorithm '" + algorithm_ +
                       "' for the minimax finish (expected mma, ccsaq or slsqp)");
    }
  }

  std::string name() const override { return "nlopt-" + algorithm_; }

  SimplexQpOutcome Solve(const SimplexQp& qp, const Eigen::VectorXd& mu0) override {
    SimplexQpOutcome outcome;
    outcome.mu = mu0;
    const unsigned n = static_cast<unsigned>(mu0.size());
    QpData data;
    data.qp = &qp;
    std::vector<double> mu(mu0.data(), mu0.data() + n);
    nlopt::result result = nlopt::FAILURE;
    try {
      nlopt::opt opt(id_, n);
      opt.set_lower_bounds(0.0);
      opt.set_upper_bounds(1.0);
      opt.set_min_objective(QpObjective, &data);
      opt.add_inequality_constraint(SumConstraint, nullptr, 1e-12);
      opt.set_ftol_rel(1e-12);
      opt.set_xtol_rel(1e-10);
      opt.set_maxeval(id_ == nlopt::LD_SLSQP ? 400 : 2000);
      if (id_ != nlopt::LD_SLSQP) opt.set_initial_step(0.1);
      double value = 0.0;
      try {
        result = opt.optimize(mu, value);
      } catch (const nlopt::roundoff_limited&) {
        result = nlopt::ROUNDOFF_LIMITED;
      } catch (const std::runtime_error&) {
        result = nlopt::FAILURE;
      }
    } catch (const std::exception&) {
      result = nlopt::INVALID_ARGS;
    }
    outcome.status = NloptStatusName(static_cast<int>(result));
    outcome.termination = NloptTermination(static_cast<int>(result));
    outcome.iterations = data.evaluations;
    const Eigen::Map<const Eigen::VectorXd> final_mu(mu.data(), n);
    if (final_mu.allFinite()) outcome.mu = ProjectOntoSimplexQpConstraints(final_mu);
    return outcome;
  }

 private:
  std::string algorithm_;
  nlopt::algorithm id_ = nlopt::LD_MMA;
};

}  // namespace

std::unique_ptr<SimplexQpSolver> MakeNloptSimplexQpSolver(const std::string& algorithm) {
  return std::make_unique<NloptSimplexQpSolver>(algorithm);
}

}  // namespace sddt::solvers
