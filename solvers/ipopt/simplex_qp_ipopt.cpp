// The minimax finish's dual (minimax_finish.hpp) with Ipopt: |live| variables in [0, 1], one
// linear constraint sum mu <= 1, the exact (constant) Hessian H. The TNLP only translates.
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <exception>
#include <memory>
#include <string>

#include "ipopt/ipopt_backend.hpp"
#include "minimax_finish.hpp"

namespace sddt::solvers {
namespace {

using Ipopt::Index;
using Ipopt::Number;

class SimplexQpTnlp : public Ipopt::TNLP {
 public:
  SimplexQpTnlp(const SimplexQp& qp, const Eigen::VectorXd& mu0) : qp_(qp), mu0_(mu0) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = static_cast<Index>(qp_.linear.size());
    m = 1;
    nnz_jac_g = n;
    nnz_h_lag = n * (n + 1) / 2;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index, Number* g_l,
                       Number* g_u) override {
    std::fill(x_l, x_l + n, 0.0);
    std::fill(x_u, x_u + n, 1.0);
    g_l[0] = -1e19;
    g_u[0] = 1.0;
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index,
                          bool init_lambda, Number*) override {
    if (init_x) std::copy(mu0_.data(), mu0_.data() + n, x);
    return !init_z && !init_lambda;
  }

  bool eval_f(Index n, const Number* x, bool, Number& obj_value) override {
    obj_value = qp_.Objective(Eigen::Map<const Eigen::VectorXd>(x, n));
    return std::isfinite(obj_value);
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad_f) override {
    Eigen::Map<Eigen::VectorXd>(grad_f, n) =
        qp_.hessian * Eigen::Map<const Eigen::VectorXd>(x, n) - qp_.linear;
    return true;
  }

  bool eval_g(Index n, const Number* x, bool, Index, Number* g) override {
    g[0] = Eigen::Map<const Eigen::VectorXd>(x, n).sum();
    return true;
  }

  bool eval_jac_g(Index n, const Number*, bool, Index, Index, Index* iRow, Index* jCol,
                  Number* values) override {
    for (Index j = 0; j < n; ++j) {
      if (values) {
        values[j] = 1.0;
      } else {
        iRow[j] = 0;
        jCol[j] = j;
      }
    }
    return true;
  }

  bool eval_h(Index n, const Number*, bool, Number obj_factor, Index, const Number*, bool, Index,
              Index* iRow, Index* jCol, Number* values) override {
    Index e = 0;
    for (Index i = 0; i < n; ++i) {
      for (Index j = 0; j <= i; ++j, ++e) {
        if (values) {
          values[e] = obj_factor * qp_.hessian(i, j);
        } else {
          iRow[e] = i;
          jCol[e] = j;
        }
      }
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    if (x) mu_ = Eigen::Map<const Eigen::VectorXd>(x, n);
  }

  const Eigen::VectorXd& mu() const { return mu_; }

 private:
  const SimplexQp& qp_;
  const Eigen::VectorXd& mu0_;
  Eigen::VectorXd mu_;
};

class IpoptSimplexQpSolver : public SimplexQpSolver {
 public:
  std::string name() const override { return "ipopt"; }

  SimplexQpOutcome Solve(const SimplexQp& qp, const Eigen::VectorXd& mu0) override {
    SimplexQpOutcome outcome;
    outcome.mu = mu0;
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication();
    Ipopt::SmartPtr<Ipopt::OptionsList> o = app->Options();
    o->SetIntegerValue("print_level", 0);
    o->SetStringValue("sb", "yes");
    o->SetStringValue("linear_solver", "mumps");
    o->SetStringValue("hessian_constant", "yes");
    o->SetStringValue("jac_c_constant", "yes");
    o->SetStringValue("jac_d_constant", "yes");
    o->SetStringValue("mu_strategy", "adaptive");
    o->SetNumericValue("tol", 1e-10);
    o->SetIntegerValue("max_iter", 200);
    Ipopt::ApplicationReturnStatus status = app->Initialize("");
    if (status != Ipopt::Solve_Succeeded) {
      outcome.status = IpoptStatusName(status);
      return outcome;
    }
    Ipopt::SmartPtr<SimplexQpTnlp> tnlp = new SimplexQpTnlp(qp, mu0);
    try {
      status = app->OptimizeTNLP(Ipopt::GetRawPtr(tnlp));
    } catch (const std::exception&) {
      status = Ipopt::NonIpopt_Exception_Thrown;
    }
    outcome.status = IpoptStatusName(status);
    outcome.termination = IpoptTermination(status);
    if (Ipopt::IsValid(app->Statistics())) outcome.iterations = app->Statistics()->IterationCount();
    if (tnlp->mu().size() == mu0.size() && tnlp->mu().allFinite()) {
      outcome.mu = ProjectOntoSimplexQpConstraints(tnlp->mu());
    }
    return outcome;
  }
};

}  // namespace

std::unique_ptr<SimplexQpSolver> MakeIpoptSimplexQpSolver() {
  return std::make_unique<IpoptSimplexQpSolver>();
}

}  // namespace sddt::solvers
