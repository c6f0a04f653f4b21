#pragma once
// Adam (Kingma and Ba) with bias correction, optionally with the gradient clipped in norm: the
// one optimiser of the paper's fit (adam_backend.cpp) and of the Neural ODE baseline
// (baselines/baselines.cpp).
#include <cmath>
#include <limits>

#include <Eigen/Core>

namespace sddt::solvers {

// Where the learning rate multiplies the bias-corrected moments m^ and v^: after the division,
// lr (m^ / (sqrt(v^) + eps)), or before it, (lr m^) / (sqrt(v^) + eps). Equal in exact arithmetic,
// rounded differently: each user keeps the order its committed results were computed with, so
// they reproduce bit for bit.
enum class AdamRateOrder { kAfterDivision, kBeforeDivision };

struct AdamOptions {
  double beta1 = 0.9, beta2 = 0.999, epsilon = 1e-8;
  // A longer gradient is scaled down to this norm first (infinite: never), so a rare exploding
  // gradient cannot throw the parameters far away.
  double max_gradient_norm = std::numeric_limits<double>::infinity();
  AdamRateOrder rate_order = AdamRateOrder::kAfterDivision;
};

class Adam {
 public:
  explicit Adam(Eigen::Index n, const AdamOptions& options = AdamOptions())
      : options_(options), m_(Eigen::VectorXd::Zero(n)), v_(Eigen::VectorXd::Zero(n)) {}

  // One step of x along the gradient g at learning rate lr.
  void Step(Eigen::VectorXd& x, const Eigen::VectorXd& g, double lr) {
    if (std::isfinite(options_.max_gradient_norm)) {
      const double norm = g.norm();
      if (norm > options_.max_gradient_norm) {
        Update(x, g * (options_.max_gradient_norm / norm), lr);
        return;
      }
    }
    Update(x, g, lr);
  }

 private:
  void Update(Eigen::VectorXd& x, const Eigen::VectorXd& g, double lr) {
    const double beta1 = options_.beta1, beta2 = options_.beta2, eps = options_.epsilon;
    ++t_;
    m_ = beta1 * m_ + (1.0 - beta1) * g;
    v_ = beta2 * v_ + (1.0 - beta2) * g.cwiseAbs2();
    const double c1 = 1.0 - std::pow(beta1, t_), c2 = 1.0 - std::pow(beta2, t_);
    if (options_.rate_order == AdamRateOrder::kAfterDivision) {
      x -= lr * ((m_ / c1).array() / ((v_ / c2).array().sqrt() + eps)).matrix();
    } else {
      x.array() -= lr * (m_.array() / c1) / ((v_.array() / c2).sqrt() + eps);
    }
  }

  AdamOptions options_;
  Eigen::VectorXd m_, v_;  // first and second moments
  int t_ = 0;              // steps taken (the bias correction's exponent)
};

}  // namespace sddt::solvers
