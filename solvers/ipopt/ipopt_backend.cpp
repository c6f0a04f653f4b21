// Ipopt backend: each active-set round is one TNLP over EpigraphSubproblem, with exact first
// derivatives, a limited-memory Hessian and MUMPS. The TNLP only translates callbacks.
#include "ipopt/ipopt_backend.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <map>
#include <string>
#include <utility>

namespace sddt::solvers {
namespace {

using Ipopt::Index;
using Ipopt::Number;

constexpr double kInfinity = 1e19;  // Ipopt's default nlp_{lower,upper}_bound_inf

// Multipliers carried from one round to the next, keyed by term index (they are invariant under
// the per-round scaling, see epigraph.hpp).
struct WarmStart {
  std::map<int, double> lambda;
  double tau_bound_multiplier = 0.0;
  bool valid = false;
};

class EpigraphTnlp : public Ipopt::TNLP {
 public:
  EpigraphTnlp(EpigraphSubproblem& sub, std::string stage, const WarmStart* warm)
      : sub_(sub), stage_(std::move(stage)), warm_(warm) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = sub_.num_variables();
    m = sub_.num_constraints();
    nnz_jac_g = sub_.JacobianNonZeros();
    nnz_h_lag = 0;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    sub_.Bounds(x_l, x_u);
    for (Index j = 0; j < n; ++j) {
      x_l[j] = std::max(x_l[j], -kInfinity);
      x_u[j] = std::min(x_u[j], kInfinity);
    }
    std::fill(g_l, g_l + m, -kInfinity);
    std::fill(g_u, g_u + m, 0.0);
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U,
                          Index m, bool init_lambda, Number* lambda) override {
    if (init_x) {
      const Eigen::VectorXd z0 = sub_.StartPoint();
      std::copy(z0.data(), z0.data() + n, x);
    }
    if (init_z) {
      std::fill(z_L, z_L + n, 0.0);
      std::fill(z_U, z_U + n, 0.0);
      if (warm_ && warm_->valid) z_L[sub_.tau_index()] = warm_->tau_bound_multiplier;
    }
    if (init_lambda) {
      for (Index r = 0; r < m; ++r) {
        double value = 0.0;
        if (warm_ && warm_->valid) {
          const auto it = warm_->lambda.find(sub_.live()[r]);
          if (it != warm_->lambda.end()) value = it->second;
        }
        lambda[r] = value;
      }
    }
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& obj_value) override {
    return Guard([&] {
      obj_value = sub_.Objective(x);
      return std::isfinite(obj_value);
    });
  }

  bool eval_grad_f(Index, const Number* x, bool, Number* grad_f) override {
    return Guard([&] {
      sub_.ObjectiveGradient(x, grad_f);
      return true;
    });
  }

  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    return Guard([&] {
      sub_.Constraints(x, g);
      return std::all_of(g, g + m, [](double v) { return std::isfinite(v); });
    });
  }

  bool eval_jac_g(Index, const Number* x, bool, Index, Index nele_jac, Index* iRow, Index* jCol,
                  Number* values) override {
    return Guard([&] {
      if (values == nullptr) {
        sub_.JacobianStructure(iRow, jCol);
        return true;
      }
      sub_.JacobianValues(x, values);
      return std::all_of(values, values + nele_jac, [](double v) { return std::isfinite(v); });
    });
  }

  // Limited-memory quasi-Newton: Ipopt never asks for the Hessian.
  bool eval_h(Index, const Number*, bool, Number, Index, const Number*, bool, Index, Index*, Index*,
              Number*) override {
    return false;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number obj_value, Number, Number,
                             Number, Number, Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = std::max(iterations_, static_cast<int>(iter));
    if (iter > 0) sub_.ReportIteration(stage_, obj_value);
    // The CPU-time limit undercounts on a shared machine: also stop on the wall clock.
    return !sub_.context().TimeUp();
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* z_L,
                         const Number*, Index m, const Number*, const Number* lambda, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    if (x) final_z_ = Eigen::Map<const Eigen::VectorXd>(x, n);
    final_warm_ = WarmStart();
    if (lambda && z_L) {
      for (Index r = 0; r < m; ++r) final_warm_.lambda[sub_.live()[r]] = lambda[r];
      final_warm_.tau_bound_multiplier = z_L[sub_.tau_index()];
      final_warm_.valid = true;
    }
  }

  const Eigen::VectorXd& final_z() const { return final_z_; }
  const WarmStart& final_warm() const { return final_warm_; }
  int iterations() const { return iterations_; }
  const std::string& error() const { return error_; }

 private:
  // Exceptions must not cross Ipopt's C++/Fortran frames: a throwing callback is an
  // evaluation error.
  template <typename F>
  bool Guard(F&& f) {
    try {
      return f();
    } catch (const std::exception& e) {
      error_ = e.what();
      return false;
    }
  }

  EpigraphSubproblem& sub_;
  std::string stage_;
  const WarmStart* warm_;
  Eigen::VectorXd final_z_;
  WarmStart final_warm_;
  int iterations_ = 0;
  std::string error_;
};

class IpoptRoundSolver : public EpigraphRoundSolver {
 public:
  explicit IpoptRoundSolver(IpoptSettings settings, double tolerance)
      : settings_(settings), tolerance_(tolerance) {}

  std::string name() const override { return "ipopt"; }
  int default_round_iterations() const override {
    // Measured on the default network (30 iterations, ellipse): rounds of 10 reach 0.21,
    // rounds of 40 reach 0.27 (the live set and trust radius adapt more often).
    return settings_.round_iterations > 0 ? settings_.round_iterations : 10;
  }

  EpigraphRoundOutcome Solve(EpigraphSubproblem& sub, int max_iterations, double time_in_seconds,
                             const std::string& stage) override {
    EpigraphRoundOutcome outcome;
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication();
    Ipopt::SmartPtr<Ipopt::OptionsList> o = app->Options();
    o->SetIntegerValue("print_level", 0);
    o->SetStringValue("sb", "yes");
    o->SetStringValue("hessian_approximation", "limited-memory");
    o->SetIntegerValue("limited_memory_max_history", settings_.lbfgs_memory);
    o->SetStringValue("linear_solver", "mumps");
    if (settings_.mumps_pivot_order >= 0) {
      o->SetIntegerValue("mumps_pivot_order", settings_.mumps_pivot_order);
    }
    o->SetStringValue("mu_strategy", settings_.adaptive_mu ? "adaptive" : "monotone");
    // The round starts feasible with every live constraint active: a large initial barrier
    // parameter only pushes t up (slacks ~ mu / lambda with lambda ~ 1 / m).
    o->SetNumericValue("mu_init", settings_.mu_init);
    o->SetNumericValue("tol", tolerance_);
    o->SetIntegerValue("max_iter", std::max(1, max_iterations));
    o->SetNumericValue("max_cpu_time", std::max(1e-3, time_in_seconds));
    const bool warm = settings_.warm_start && warm_.valid;
    if (warm) {
      o->SetStringValue("warm_start_init_point", "yes");
      o->SetNumericValue("warm_start_bound_push", 1e-6);
      o->SetNumericValue("warm_start_mult_bound_push", 1e-6);
    }
    // No options file: Initialize("") reads nothing.
    Ipopt::ApplicationReturnStatus status = app->Initialize("");
    if (status != Ipopt::Solve_Succeeded) {
      outcome.status = IpoptStatusName(status);
      outcome.message = "Ipopt failed to initialise";
      outcome.fatal = true;
      return outcome;
    }
    Ipopt::SmartPtr<EpigraphTnlp> tnlp = new EpigraphTnlp(sub, stage, warm ? &warm_ : nullptr);
    try {
      status = app->OptimizeTNLP(Ipopt::GetRawPtr(tnlp));
    } catch (const std::exception& e) {
      status = Ipopt::NonIpopt_Exception_Thrown;
      outcome.message = e.what();
    }
    outcome.status = IpoptStatusName(status);
    outcome.termination = IpoptTermination(status);
    outcome.iterations = tnlp->iterations();
    if (Ipopt::IsValid(app->Statistics())) outcome.iterations = app->Statistics()->IterationCount();
    outcome.z = tnlp->final_z();
    if (!tnlp->error().empty()) outcome.message = tnlp->error();
    // Errors in the problem or the installation stop the whole solve; numerical trouble only
    // this round (the driver restarts from the best point).
    switch (status) {
      case Ipopt::Not_Enough_Degrees_Of_Freedom:
      case Ipopt::Invalid_Problem_Definition:
      case Ipopt::Invalid_Option:
      case Ipopt::Unrecoverable_Exception:
      case Ipopt::NonIpopt_Exception_Thrown:
      case Ipopt::Insufficient_Memory:
      case Ipopt::Internal_Error:
        outcome.fatal = true;
        break;
      default:
        break;
    }
    if (outcome.termination != FitTermination::kFailure && tnlp->final_warm().valid) {
      warm_ = tnlp->final_warm();
    } else {
      warm_ = WarmStart();
    }
    return outcome;
  }

 private:
  IpoptSettings settings_;
  double tolerance_;
  WarmStart warm_;
};

}  // namespace

std::string IpoptStatusName(int s) {
  switch (static_cast<Ipopt::ApplicationReturnStatus>(s)) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception:
      return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown:
      return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory:
      return "Insufficient_Memory";
    case Ipopt::Internal_Error:
      return "Internal_Error";
  }
  return "Unknown_Ipopt_Status_" + std::to_string(s);
}

FitTermination IpoptTermination(int s) {
  switch (static_cast<Ipopt::ApplicationReturnStatus>(s)) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
      return FitTermination::kConvergence;
    case Ipopt::Maximum_Iterations_Exceeded:
    case Ipopt::Maximum_CpuTime_Exceeded:
    case Ipopt::User_Requested_Stop:
    case Ipopt::Feasible_Point_Found:
    // The step became negligible: Ipopt stopped at a point it could not improve, usually a
    // (nearly) optimal one; the driver's own test decides convergence.
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return FitTermination::kNoConvergence;
    default:
      return FitTermination::kFailure;
  }
}

void EvaluateIpoptProgram(EpigraphSubproblem& sub, const Eigen::VectorXd& z, Eigen::VectorXd* g,
                          Eigen::MatrixXd* jacobian) {
  Ipopt::SmartPtr<EpigraphTnlp> tnlp = new EpigraphTnlp(sub, "probe", nullptr);
  Index n = 0, m = 0, nnz = 0, nnz_h = 0;
  Ipopt::TNLP::IndexStyleEnum style;
  tnlp->get_nlp_info(n, m, nnz, nnz_h, style);
  g->resize(m);
  tnlp->eval_g(n, z.data(), true, m, g->data());
  std::vector<Index> rows(nnz), cols(nnz);
  std::vector<Number> values(nnz);
  tnlp->eval_jac_g(n, nullptr, true, m, nnz, rows.data(), cols.data(), nullptr);
  tnlp->eval_jac_g(n, z.data(), false, m, nnz, nullptr, nullptr, values.data());
  jacobian->setZero(m, n);
  for (Index e = 0; e < nnz; ++e) (*jacobian)(rows[e], cols[e]) += values[e];
}

BackendResult RunIpoptWithSettings(BackendContext& context, const Eigen::VectorXd& x0,
                                   const IpoptSettings& settings) {
  EpigraphDriverOptions driver = DriverOptionsFrom(context.options());
  if (settings.trust_radius >= 0.0) driver.trust_radius = settings.trust_radius;
  if (settings.max_live_rows > 0) {
    driver.active_constraints = std::min(driver.active_constraints, settings.max_live_rows);
    driver.max_live_factor = 1;
  }
  // Ipopt's tol is absolute on the scaled program (t ~ 1 at each round's start).
  IpoptRoundSolver solver(settings, std::max(1e-10, driver.tolerance));
  return SolveEpigraph(context, x0, solver, driver);
}

BackendResult RunIpopt(BackendContext& context, const Eigen::VectorXd& x0) {
  return RunIpoptWithSettings(context, x0, IpoptSettings());
}

}  // namespace sddt::solvers
