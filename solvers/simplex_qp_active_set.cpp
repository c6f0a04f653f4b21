// The minimax finish's dual (minimax_finish.hpp) solved exactly by a primal active-set method
// (Nocedal & Wright, Numerical Optimization, 2nd ed., Algorithm 16.3).
//
// With a slack s = 1 - sum mu the feasible set is the standard simplex z = (mu, s) >= 0,
// sum z = 1, and the objective 1/2 z^T Hz z - bz.z has Hz = [H 0; 0 0] + eps I. The ridge eps,
// 1e-12 of the larger of H's diagonal and |b| (up to 1e4 times more for a block that round-off
// leaves indefinite), makes every equality subproblem positive definite (H is a Gram matrix,
// singular whenever live rows are dependent) and moves the optimum by about eps. Each iteration
// solves the equality subproblem on the free variables F (z_i = 0 off F),
//   Hz_FF z_F + nu 1 = bz_F,  sum z_F = 1,
// with one Cholesky factorisation of Hz_FF, then steps to it or to the first bound in the way.
// At a feasible subproblem optimum the bound z_i >= 0 off F has the multiplier (Hz z - bz)_i + nu;
// the most negative one's variable is freed, and none negative is the optimum. A freed variable
// that cannot move (round-off made its multiplier negative) is bound again and the next tried.
//
// The finish's duals have |live| <= 128 variables and a few dozen in the optimal support, so a
// solve is a few dozen small factorisations (0.2 to 6 ms per fit on the paper shapes) where the
// first-order NLopt methods stop at their evaluation limit after thousands of evaluations
// (solvers/README.md).
#include <Eigen/Cholesky>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "minimax_finish.hpp"

namespace sddt::solvers {
namespace {

class ActiveSetSimplexQpSolver : public SimplexQpSolver {
 public:
  std::string name() const override { return "active-set"; }

  SimplexQpOutcome Solve(const SimplexQp& qp, const Eigen::VectorXd& mu0) override {
    SimplexQpOutcome outcome;
    outcome.mu = ProjectOntoSimplexQpConstraints(mu0);
    const int L = static_cast<int>(qp.linear.size());
    if (qp.hessian.rows() != L || qp.hessian.cols() != L || mu0.size() != L) {
      outcome.status = "INVALID_ARGS";
      return outcome;
    }
    if (!qp.hessian.allFinite() || !qp.linear.allFinite()) {
      outcome.status = "NON_FINITE_PROBLEM";
      return outcome;
    }
    const int n = L + 1;  // the slack last
    const double diag_max = L > 0 ? std::max(0.0, qp.hessian.diagonal().maxCoeff()) : 0.0;
    const double b_max = L > 0 ? qp.linear.cwiseAbs().maxCoeff() : 0.0;
    // The problem's scale (1e-300: an all-zero problem, whose every feasible point is optimal).
    const double scale = std::max(diag_max, b_max) + 1e-300;
    const double base_ridge = 1e-12 * scale;
    double ridge = base_ridge;
    auto bz = [&](int i) { return i < L ? qp.linear[i] : 0.0; };

    // The start: mu0 on the constraints, entries that round-off made tiny treated as zero.
    Eigen::VectorXd z(n);
    z.head(L) = outcome.mu;
    for (int i = 0; i < L; ++i) {
      if (z[i] < 1e-14) z[i] = 0.0;
    }
    z[L] = std::max(0.0, 1.0 - z.head(L).sum());
    if (z[L] < 1e-14) z[L] = 0.0;
    z /= z.sum();  // positive: the slack is 1 when every mu is zero
    std::vector<char> is_free(n), tried(n, 0);
    for (int i = 0; i < n; ++i) is_free[i] = z[i] > 0.0;

    const int max_iterations = 4 * n + 20;
    std::vector<int> F;
    Eigen::MatrixXd K, rhs, y;
    Eigen::VectorXd h_z(n);
    bool optimal = false, singular = false;
    int iterations = 0, entered = -1;
    while (iterations < max_iterations) {
      ++iterations;
      F.clear();
      for (int i = 0; i < n; ++i) {
        if (is_free[i]) F.push_back(i);
      }
      const int m = static_cast<int>(F.size());
      K.resize(m, m);  // [H 0; 0 0] on F, without the ridge
      rhs.resize(m, 2);
      for (int a = 0; a < m; ++a) {
        for (int c = 0; c < m; ++c) K(a, c) = F[a] < L && F[c] < L ? qp.hessian(F[a], F[c]) : 0.0;
        rhs(a, 0) = bz(F[a]);
        rhs(a, 1) = 1.0;
      }
      // Round-off can leave the ridged block indefinite (H's own error grows with the size of the
      // rows it is formed from): a larger ridge for this block then (at most 1e-8 of the scale),
      // never an indefinite solve.
      bool factorised = false;
      for (int attempt = 0; attempt < 3 && !factorised; ++attempt) {
        ridge = base_ridge * (attempt == 0 ? 1.0 : attempt == 1 ? 1e2 : 1e4);
        const Eigen::LLT<Eigen::MatrixXd> llt(K + ridge * Eigen::MatrixXd::Identity(m, m));
        if (llt.info() == Eigen::Success) {
          y = llt.solve(rhs);
          factorised = true;
        }
      }
      const double ones = factorised ? y.col(1).sum() : 0.0;
      if (!factorised || !y.allFinite() || !(ones > 0.0)) {
        singular = true;  // the last feasible z is the answer
        break;
      }
      const double nu = (y.col(0).sum() - 1.0) / ones;
      const Eigen::VectorXd target = y.col(0) - nu * y.col(1);

      // Step towards the subproblem's optimum, stopping at the first variable that reaches zero
      // (on a tie, the one just freed).
      double alpha = 1.0;
      int blocking = -1;
      for (int a = 0; a < m; ++a) {
        const double from = z[F[a]], to = target[a];
        if (to < 0.0) {
          const double step = from / (from - to);
          if (step < alpha || (step == alpha && F[a] == entered)) {
            alpha = step;
            blocking = a;
          }
        }
      }
      if (blocking >= 0 && alpha == 0.0 && F[blocking] == entered) {
        // Freeing it gives no descent: its negative multiplier was round-off. Back to the last
        // free set, and the next most negative multiplier.
        is_free[entered] = 0;
        tried[entered] = 1;
        entered = -1;
        continue;
      }
      // A step after freeing a variable, or one that moves: the bound variables' multipliers
      // change, and each may be tried again.
      if (entered >= 0 || (blocking >= 0 && alpha > 0.0)) std::fill(tried.begin(), tried.end(), 0);
      for (int a = 0; a < m; ++a) {
        double& v = z[F[a]];
        v = blocking < 0 ? target[a] : std::max(0.0, v + alpha * (target[a] - v));
        if (a == blocking || (v == 0.0 && target[a] < 0.0)) {
          v = 0.0;
          is_free[F[a]] = 0;
        }
      }
      entered = -1;
      if (blocking >= 0) continue;

      // At the subproblem's optimum: the bounds' multipliers (Hz z - bz)_i + nu off F (the ridge
      // adds nothing there, z_i = 0); above -tol counts as non-negative (the solve's round-off).
      h_z.setZero();
      for (int k : F) {
        if (k < L) h_z.head(L) += z[k] * qp.hessian.col(k);
      }
      const double tol = std::max(1e-12 * scale, ridge);
      double most_negative = -tol;
      for (int i = 0; i < n; ++i) {
        if (is_free[i] || tried[i]) continue;
        const double multiplier = h_z[i] - bz(i) + nu;
        if (multiplier < most_negative) {
          most_negative = multiplier;
          entered = i;
        }
      }
      if (entered < 0) {
        optimal = true;
        break;
      }
      is_free[entered] = 1;
    }
    outcome.iterations = iterations;
    outcome.status = optimal ? "OPTIMAL" : singular ? "SINGULAR_SUBPROBLEM" : "MAXITER_REACHED";
    // Not optimal: the last iterate is still feasible, and no worse than the start (the start
    // itself with entries below 1e-14 dropped).
    outcome.termination = optimal ? FitTermination::kConvergence : FitTermination::kNoConvergence;
    outcome.mu = ProjectOntoSimplexQpConstraints(z.head(L));
    return outcome;
  }
};

}  // namespace

std::unique_ptr<SimplexQpSolver> MakeActiveSetSimplexQpSolver() {
  return std::make_unique<ActiveSetSimplexQpSolver>();
}

}  // namespace sddt::solvers
