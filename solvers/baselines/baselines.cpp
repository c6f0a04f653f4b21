// The paper's two baselines: the Hausdorff-optimal base circle (NLopt derivative-free on the exact
// polyline Hausdorff distance, through solvers/nlopt) and a Neural ODE trained by reverse mode
// through an unrolled RK4.
#include "sddt/baselines.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>

#include "adam/adam.hpp"
#include "nlopt/derivative_free.hpp"
#include "sddt/constants.hpp"
#include "sddt/error.hpp"
#include "sddt/polyline_distance.hpp"
#include "sddt/sketch.hpp"

namespace sddt {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// A circle as a closed polyline fine enough that its chord error (r (1 - cos(pi / n))) is below
// 2e-5 r, far under any Hausdorff difference that matters here.
constexpr int kCircleVertices = 512;
constexpr int kObjectiveSamples = 1024;

Eigen::Matrix2Xd CirclePolyline(const Eigen::Vector2d& centre, double radius) {
  Eigen::Matrix2Xd circle(2, kCircleVertices);
  for (int i = 0; i < kCircleVertices; ++i) {
    const double phi = 2.0 * kPi * i / kCircleVertices;
    circle.col(i) = centre + radius * Eigen::Vector2d(std::cos(phi), std::sin(phi));
  }
  return circle;
}

// The base circle's local search is NLopt's (solvers/nlopt): a build without NLopt has none.
void LocalSearch(const solvers::DerivativeFreeObjective& objective, std::vector<double>& x,
                 const solvers::DerivativeFreeOptions& options) {
#if SDDT_WITH_NLOPT
  try {
    solvers::MinimizeDerivativeFree(objective, x, options);
  } catch (const Error& e) {
    throw Error(std::string("FitBaseCircle: ") + e.what());
  }
#else
  (void)objective, (void)x, (void)options;
  throw InputError(
      "FitBaseCircle: the base-circle baseline needs NLopt, and this sddt was built with "
      "SDDT_WITH_NLOPT=OFF");
#endif
}

void CheckSketch(const Eigen::Matrix2Xd& sketch, const char* who) {
  if (sketch.cols() < 3) {
    throw InputError(std::string(who) + ": the sketch needs at least 3 points, got " +
                     std::to_string(sketch.cols()));
  }
  if (!sketch.allFinite())
    throw InputError(std::string(who) + ": the sketch has non-finite points");
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Base circle.

bool BaseCircleOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (algorithm != "sbplx" && algorithm != "neldermead")
    return fail("algorithm must be 'sbplx' or 'neldermead', got '" + algorithm + "'");
  if (max_evaluations < 10) return fail("max_evaluations must be >= 10");
  if (!(relative_tolerance > 0.0) || relative_tolerance >= 1.0)
    return fail("relative_tolerance must be in (0, 1)");
  if (restarts < 0) return fail("restarts must be >= 0");
  return true;
}

BaseCircleResult FitBaseCircle(const Eigen::Matrix2Xd& sketch, const BaseCircleOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("FitBaseCircle options: " + why);
  CheckSketch(sketch, "FitBaseCircle");
  const auto start = Clock::now();
  // Work in normalised coordinates (centroid at 0, mean radius 1): scale-free tolerances.
  const Normalisation n = NormaliseSketch(sketch);
  const Eigen::Matrix2Xd u = ToNormalised(n, sketch);
  const double tolerance = 1e-7;  // normalised units, of the reported HausdorffPolylines

  BaseCircleResult result;
  int evaluations = 0;
  // The objective the simplex sees: sketch -> circle exactly (|p - c| - r is largest at a vertex,
  // r - |p - c| at a segment's point closest to c), circle -> sketch at kObjectiveSamples points
  // of the circle against the sketch's AABB tree (built once; a lower bound within half the
  // spacing, the distance being 1-Lipschitz along the circle). Far cheaper than
  // HausdorffPolylines per evaluation; the reported value below is HausdorffPolylines'.
  const PolylineDistance to_sketch(u);
  Eigen::Matrix2Xd samples(2, kObjectiveSamples);
  Eigen::VectorXd distance;
  auto objective = [&](const std::vector<double>& x) {
    ++evaluations;
    const double r = x[2];
    if (!(r > 0.0)) return 1e6;
    const Eigen::Vector2d c(x[0], x[1]);
    double h = 0.0;
    const Eigen::Index m = u.cols();
    for (Eigen::Index i = 0; i < m; ++i) {
      const Eigen::Vector2d a = u.col(i), b = u.col((i + 1) % m);
      h = std::max(h, (a - c).norm() - r);
      const Eigen::Vector2d ab = b - a;
      const double len2 = ab.squaredNorm();
      const double t = len2 > 0.0 ? std::clamp((c - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      h = std::max(h, r - (a + t * ab - c).norm());
    }
    for (int k = 0; k < kObjectiveSamples; ++k) {
      const double phi = 2.0 * kPi * k / kObjectiveSamples;
      samples.col(k) = c + r * Eigen::Vector2d(std::cos(phi), std::sin(phi));
    }
    to_sketch.Query(samples, &distance);
    return std::max(h, distance.maxCoeff());
  };
  std::vector<double> x = {0.0, 0.0, 1.0};  // centroid, mean radius
  result.initial_hausdorff =
      HausdorffPolylines(CirclePolyline(Eigen::Vector2d::Zero(), 1.0), u, tolerance).value *
      n.scale;

  solvers::DerivativeFreeOptions search;
  search.method = options.algorithm == "sbplx" ? solvers::DerivativeFreeMethod::kSubplex
                                               : solvers::DerivativeFreeMethod::kNelderMead;
  search.lower_bounds = {-1e3, -1e3, 1e-6};
  search.upper_bounds = {1e3, 1e3, 1e3};
  search.xtol_rel = options.relative_tolerance;
  search.max_evaluations = std::max(10, options.max_evaluations / (options.restarts + 1));
  double step = 0.2;
  for (int round = 0; round <= options.restarts; ++round) {
    search.initial_step = {step, step, step};
    LocalSearch(objective, x, search);  // x: the best point so far
    step *= 0.25;                       // restart with a smaller simplex around it
  }
  result.centre = n.FromNormalised(Eigen::Vector2d(x[0], x[1]));
  result.radius = x[2] * n.scale;
  // Report the exact distance in the sketch's own units (scale-invariant up to round-off).
  result.hausdorff =
      HausdorffPolylines(CirclePolyline(result.centre, result.radius), sketch, tolerance * n.scale)
          .value;
  result.hausdorff_normalised = result.hausdorff / BoundingBoxDiagonal(sketch);
  result.evaluations = evaluations;
  result.total_time_in_seconds = Seconds(start);
  return result;
}

Model BaseSystemModel(const BaseCircleResult& circle, const InnArchitecture& architecture) {
  return Model::Identity(circle.radius, circle.centre, architecture);
}

// ---------------------------------------------------------------------------------------------
// Neural ODE.

namespace {

// Views of the parameter vector (layout in the header).
struct MlpView {
  Eigen::Map<const Eigen::MatrixXd> W1, W2, W3;
  Eigen::Map<const Eigen::VectorXd> b1, b2, b3;
  MlpView(const double* p, int w)
      : W1(p, w, 2),
        W2(p + 3 * w, w, w),
        W3(p + 3 * w + w * w + w, 2, w),
        b1(p + 2 * w, w),
        b2(p + 3 * w + w * w, w),
        b3(p + 3 * w + w * w + w + 2 * w, 2) {}
};

}  // namespace

NeuralOde::NeuralOde(int width, const Normalisation& normalisation, double alpha,
                     const Eigen::VectorXd& parameters)
    : width_(width), normalisation_(normalisation), alpha_(alpha) {
  if (width < 1 || width > kMaxWidth)
    throw InputError("NeuralOde: width must be in [1, 1024], got " + std::to_string(width));
  if (!(normalisation.scale > 0.0) || !normalisation.centre.allFinite())
    throw InputError("NeuralOde: invalid normalisation");
  if (!(alpha > 0.0) || !std::isfinite(alpha)) throw InputError("NeuralOde: alpha must be > 0");
  set_parameters(parameters);
}

void NeuralOde::set_parameters(const Eigen::VectorXd& parameters) {
  if (parameters.size() != NumParameters(width_)) {
    throw InputError("NeuralOde: expected " + std::to_string(NumParameters(width_)) +
                     " parameters, got " + std::to_string(parameters.size()));
  }
  if (!parameters.allFinite()) throw InputError("NeuralOde: non-finite parameters");
  parameters_ = parameters;
}

NeuralOde NeuralOde::Random(int width, const Normalisation& normalisation, double alpha,
                            std::uint64_t seed) {
  if (width < 1 || width > kMaxWidth)
    throw InputError("NeuralOde: width must be in [1, 1024], got " + std::to_string(width));
  std::mt19937_64 rng(seed);
  Eigen::VectorXd p = Eigen::VectorXd::Zero(NumParameters(width));
  auto fill = [&](int offset, int rows, int cols) {
    const double limit = std::sqrt(6.0 / (rows + cols));
    std::uniform_real_distribution<double> d(-limit, limit);
    for (int i = 0; i < rows * cols; ++i) p[offset + i] = d(rng);
  };
  fill(0, width, 2);
  fill(3 * width, width, width);
  fill(3 * width + width * width + width, 2, width);
  return NeuralOde(width, normalisation, alpha, p);
}

Eigen::Vector2d NeuralOde::NormalisedVelocity(const Eigen::Vector2d& u) const {
  const MlpView m(parameters_.data(), width_);
  const Eigen::VectorXd h1 = (m.W1 * u + m.b1).array().tanh();
  const Eigen::VectorXd h2 = (m.W2 * h1 + m.b2).array().tanh();
  return m.W3 * h2 + m.b3;
}

void NeuralOde::VelocityVjp(const Eigen::Vector2d& u, const Eigen::Vector2d& g,
                            Eigen::Vector2d* g_u, Eigen::VectorXd* g_theta) const {
  const int w = width_;
  const MlpView m(parameters_.data(), w);
  const Eigen::VectorXd h1 = (m.W1 * u + m.b1).array().tanh();
  const Eigen::VectorXd h2 = (m.W2 * h1 + m.b2).array().tanh();
  const Eigen::VectorXd gz2 = (m.W3.transpose() * g).array() * (1.0 - h2.array().square());
  const Eigen::VectorXd gz1 = (m.W2.transpose() * gz2).array() * (1.0 - h1.array().square());
  if (g_u) *g_u = m.W1.transpose() * gz1;
  if (g_theta) {
    double* p = g_theta->data();
    Eigen::Map<Eigen::MatrixXd>(p, w, 2).noalias() += gz1 * u.transpose();
    Eigen::Map<Eigen::VectorXd>(p + 2 * w, w) += gz1;
    Eigen::Map<Eigen::MatrixXd>(p + 3 * w, w, w).noalias() += gz2 * h1.transpose();
    Eigen::Map<Eigen::VectorXd>(p + 3 * w + w * w, w) += gz2;
    Eigen::Map<Eigen::MatrixXd>(p + 4 * w + w * w, 2, w).noalias() += g * h2.transpose();
    Eigen::Map<Eigen::VectorXd>(p + 6 * w + w * w, 2) += g;
  }
}

Eigen::Vector3d NeuralOde::Velocity(const Eigen::Vector3d& p_S) const {
  const Eigen::Vector2d v =
      normalisation_.scale *
      NormalisedVelocity(normalisation_.ToNormalised(Eigen::Vector2d(p_S.x(), p_S.z())));
  return Eigen::Vector3d(v.x(), -alpha_ * p_S.y(), v.y());
}

namespace {

// One RK4 step; the four stage inputs are written to `stages` (2 x 4) when non-null.
Eigen::Vector2d Rk4Step(const NeuralOde& ode, const Eigen::Vector2d& x, double h,
                        Eigen::Matrix<double, 2, 4>* stages) {
  const Eigen::Vector2d k1 = ode.NormalisedVelocity(x);
  const Eigen::Vector2d a2 = x + 0.5 * h * k1;
  const Eigen::Vector2d k2 = ode.NormalisedVelocity(a2);
  const Eigen::Vector2d a3 = x + 0.5 * h * k2;
  const Eigen::Vector2d k3 = ode.NormalisedVelocity(a3);
  const Eigen::Vector2d a4 = x + h * k3;
  const Eigen::Vector2d k4 = ode.NormalisedVelocity(a4);
  if (stages) *stages << x, a2, a3, a4;
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

}  // namespace

double NeuralOdeRolloutLoss(const NeuralOde& ode, const Eigen::Matrix2Xd& targets, int substeps,
                            Eigen::VectorXd* gradient) {
  const Eigen::Index k_samples = targets.cols();
  if (k_samples < 3 || substeps < 1) throw InputError("NeuralOdeRolloutLoss: need >= 3 targets");
  const Eigen::Index steps = k_samples * substeps;
  const double h = NeuralOde::kPeriod / static_cast<double>(steps);
  const auto np = static_cast<int>(NeuralOde::NumParameters(ode.width()));  // width <= 1024
  if (gradient) gradient->setZero(np);

  Eigen::Matrix2Xd states(2, steps + 1);
  std::vector<Eigen::Matrix<double, 2, 4>> stages(gradient ? static_cast<std::size_t>(steps) : 0);
  states.col(0) = targets.col(0);
  double loss = 0.0;
  for (Eigen::Index n = 0; n < steps; ++n) {
    states.col(n + 1) =
        Rk4Step(ode, states.col(n), h, gradient ? &stages[static_cast<std::size_t>(n)] : nullptr);
    if ((n + 1) % substeps == 0) {
      loss += (states.col(n + 1) - targets.col(((n + 1) / substeps) % k_samples)).squaredNorm();
    }
  }
  loss /= static_cast<double>(k_samples);
  if (!std::isfinite(loss) || !states.allFinite()) {
    if (gradient) gradient->setZero(np);
    return std::numeric_limits<double>::infinity();
  }
  if (!gradient) return loss;

  // Reverse sweep: lambda = dL/dx_{n+1}, pulled back through each step's four stages.
  Eigen::Vector2d lambda = Eigen::Vector2d::Zero();
  Eigen::Vector2d g;
  for (Eigen::Index n = steps - 1; n >= 0; --n) {
    if ((n + 1) % substeps == 0) {
      lambda += (2.0 / static_cast<double>(k_samples)) *
                (states.col(n + 1) - targets.col(((n + 1) / substeps) % k_samples));
    }
    const auto& a = stages[static_cast<std::size_t>(n)];
    Eigen::Vector2d gk1 = (h / 6.0) * lambda, gk2 = (h / 3.0) * lambda, gk3 = (h / 3.0) * lambda;
    const Eigen::Vector2d gk4 = (h / 6.0) * lambda;
    Eigen::Vector2d gx = lambda;
    ode.VelocityVjp(a.col(3), gk4, &g, gradient);
    gx += g;
    gk3 += h * g;
    ode.VelocityVjp(a.col(2), gk3, &g, gradient);
    gx += g;
    gk2 += 0.5 * h * g;
    ode.VelocityVjp(a.col(1), gk2, &g, gradient);
    gx += g;
    gk1 += 0.5 * h * g;
    ode.VelocityVjp(a.col(0), gk1, &g, gradient);
    gx += g;
    lambda = gx;
  }
  if (!gradient->allFinite()) {
    gradient->setZero(np);
    return std::numeric_limits<double>::infinity();
  }
  return loss;
}

Eigen::Matrix2Xd NeuralOdeTrajectory(const NeuralOde& ode, const Eigen::Vector2d& u0, int samples,
                                     int substeps, int laps) {
  if (samples < 1 || substeps < 1 || laps < 1)
    throw InputError("NeuralOdeTrajectory: samples, substeps and laps must be >= 1");
  const double h = NeuralOde::kPeriod / (static_cast<double>(samples) * substeps);
  Eigen::Matrix2Xd x(2, static_cast<Eigen::Index>(samples) * laps + 1);
  x.col(0) = u0;
  Eigen::Vector2d s = u0;
  for (Eigen::Index k = 1; k < x.cols(); ++k) {
    for (int i = 0; i < substeps; ++i) s = Rk4Step(ode, s, h, nullptr);
    x.col(k) = s;
  }
  return x;
}

bool NeuralOdeOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (width < 1 || width > NeuralOde::kMaxWidth) return fail("width must be in [1, 1024]");
  if (samples < 8 || samples > 100000) return fail("samples must be in [8, 100000]");
  if (substeps < 1 || substeps > 64) return fail("substeps must be in [1, 64]");
  if (pretrain_iterations < 0 || iterations < 0)
    return fail("pretrain_iterations and iterations must be >= 0");
  if (!(learning_rate > 0.0) || !(final_learning_rate > 0.0))
    return fail("learning rates must be > 0");
  if (!(alpha > 0.0) || !std::isfinite(alpha)) return fail("alpha must be > 0");
  if (!(max_time_in_seconds > 0.0)) return fail("max_time_in_seconds must be > 0");
  return true;
}

namespace {

// The gradient is clipped in norm so a rare exploding rollout gradient cannot throw the field far
// away; the learning rate multiplies before the division, as the committed results were computed.
solvers::Adam MakeAdam(int n) {
  solvers::AdamOptions options;
  options.max_gradient_norm = 10.0;
  options.rate_order = solvers::AdamRateOrder::kBeforeDivision;
  return solvers::Adam(n, options);
}

}  // namespace

NeuralOde FitNeuralOde(const Eigen::Matrix2Xd& sketch, const NeuralOdeOptions& options,
                       NeuralOdeSummary* summary) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("FitNeuralOde options: " + why);
  CheckSketch(sketch, "FitNeuralOde");
  const auto start = Clock::now();
  NeuralOdeSummary local;
  NeuralOdeSummary& s = summary ? *summary : local;
  s = NeuralOdeSummary();

  const Normalisation n = NormaliseSketch(sketch);
  const Eigen::Matrix2Xd targets = ToNormalised(n, ResampleByArcLength(sketch, options.samples));
  const int k = options.samples;
  NeuralOde ode = NeuralOde::Random(options.width, n, options.alpha, options.seed);
  const auto np = static_cast<int>(NeuralOde::NumParameters(options.width));  // width <= 1024
  s.num_parameters = np;

  // Collocation warm start on the finite-difference velocity of the resampled sketch.
  const double h = NeuralOde::kPeriod / k;
  Eigen::Matrix2Xd velocity(2, k);
  for (int i = 0; i < k; ++i)
    velocity.col(i) = (targets.col((i + 1) % k) - targets.col((i + k - 1) % k)) / (2.0 * h);
  Eigen::VectorXd theta = ode.parameters();
  {
    solvers::Adam adam = MakeAdam(np);
    Eigen::VectorXd grad(np);
    for (int it = 0; it < options.pretrain_iterations; ++it) {
      if (Seconds(start) > 0.25 * options.max_time_in_seconds) break;
      grad.setZero();
      for (int i = 0; i < k; ++i) {
        const Eigen::Vector2d r = ode.NormalisedVelocity(targets.col(i)) - velocity.col(i);
        ode.VelocityVjp(targets.col(i), (2.0 / k) * r, nullptr, &grad);
      }
      adam.Step(theta, grad, options.learning_rate);
      ode.set_parameters(theta);
    }
  }

  // Rollout loss, exact gradients, Adam with exponential learning-rate decay; keep the best.
  Eigen::VectorXd grad(np);
  double loss = NeuralOdeRolloutLoss(ode, targets, options.substeps, &grad);
  s.initial_loss = loss;
  double best_loss = loss;
  Eigen::VectorXd best = theta;
  solvers::Adam adam = MakeAdam(np);
  const double decay =
      options.iterations > 1
          ? std::log(options.final_learning_rate / options.learning_rate) / (options.iterations - 1)
          : 0.0;
  int it = 0;
  bool timed_out = false;
  for (; it < options.iterations; ++it) {
    if (Seconds(start) > options.max_time_in_seconds) {
      timed_out = true;
      break;
    }
    if (!std::isfinite(loss)) {
      // Diverged: go back to the best parameters and carry on with a fresh optimiser state.
      theta = best;
      adam = MakeAdam(np);
    } else {
      adam.Step(theta, grad, options.learning_rate * std::exp(decay * it));
    }
    ode.set_parameters(theta);
    loss = NeuralOdeRolloutLoss(ode, targets, options.substeps, &grad);
    if (loss < best_loss) {
      best_loss = loss;
      best = theta;
    }
  }
  ode.set_parameters(best);
  s.iterations = it;
  s.final_loss = best_loss;
  s.converged = !timed_out;
  s.message = timed_out ? "time limit after " + std::to_string(it) + " rollout iterations"
                        : "ran " + std::to_string(it) + " rollout iterations";
  s.total_time_in_seconds = Seconds(start);
  return ode;
}

}  // namespace sddt
