// Rollouts with Boost.Odeint: classic RK4 at the sample spacing, or Dormand-Prince 5(4) with
// step-size control and dense output interpolated at the sample times; or, for a policy, the
// exact flow through its INN and the base system's closed form.
#include "sddt/rollout.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include <boost/numeric/odeint.hpp>

#include "sddt/error.hpp"

namespace sddt {
namespace {

namespace odeint = boost::numeric::odeint;
using State = std::array<double, 3>;

// Sample times 0, dt, 2 dt, ..., with the last one at exactly `duration`.
std::vector<double> TimeGrid(double duration, double dt) {
  const double steps = std::ceil(duration / dt - 1e-9);
  const long n = static_cast<long>(std::max(1.0, steps));
  std::vector<double> times(static_cast<std::size_t>(n) + 1);
  for (long k = 0; k <= n; ++k) times[static_cast<std::size_t>(k)] = std::min(k * dt, duration);
  times.back() = duration;
  return times;
}

// The advice fits the method that failed: RK4's fixed step can be too coarse, dopri5 already
// adapts its step, so there the field itself diverges from that start.
[[noreturn]] void ThrowNonFinite(Eigen::Index trajectory, double t, RolloutOptions::Method method) {
  std::ostringstream message;
  message << "rollout: trajectory " << trajectory << " became non-finite at t = " << t;
  if (method == RolloutOptions::Method::kRk4) {
    message << " (the state diverged; try a smaller --dt or --method dopri5)";
  } else if (method == RolloutOptions::Method::kExact) {
    message << " (the model's network F overflows at the base state this start reaches: its "
               "weights are too large for double precision there)";
  } else {
    message << " (the state diverged although dopri5 adapts its step: the vector field grows "
               "without bound from this start; start nearer the cycle or shorten --duration)";
  }
  throw Error(message.str());
}

bool Finite(const State& x) {
  return std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]);
}

std::vector<Trajectory> RolloutImpl(const VectorField& field, const Eigen::Matrix3Xd& starts,
                                    const RolloutOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("rollout options: " + why);
  const std::vector<double> times = TimeGrid(options.duration, options.dt);
  const auto num_samples = static_cast<Eigen::Index>(times.size());

  const auto system = [&field](const State& x, State& dxdt, double /*t*/) {
    const Eigen::Vector3d v = field(Eigen::Vector3d(x[0], x[1], x[2]));
    dxdt = {v.x(), v.y(), v.z()};
  };

  std::vector<Trajectory> trajectories(static_cast<std::size_t>(starts.cols()));
  for (Eigen::Index j = 0; j < starts.cols(); ++j) {
    Trajectory& trajectory = trajectories[static_cast<std::size_t>(j)];
    trajectory.t = Eigen::Map<const Eigen::VectorXd>(times.data(), num_samples);
    trajectory.x.resize(3, num_samples);
    State x = {starts(0, j), starts(1, j), starts(2, j)};
    if (!Finite(x)) ThrowNonFinite(j, 0.0, options.method);
    Eigen::Index k = 0;
    double last_time = 0.0;
    const auto observe = [&](const State& s, double t) {
      if (!Finite(s)) ThrowNonFinite(j, t, options.method);
      last_time = t;
      if (k < num_samples) trajectory.x.col(k++) = Eigen::Vector3d(s[0], s[1], s[2]);
    };
    try {
      if (options.method == RolloutOptions::Method::kRk4) {
        odeint::runge_kutta4<State> stepper;
        observe(x, times[0]);
        for (std::size_t i = 1; i < times.size(); ++i) {
          stepper.do_step(system, x, times[i - 1], times[i] - times[i - 1]);
          observe(x, times[i]);
        }
      } else {
        auto stepper = odeint::make_dense_output(options.abs_tol, options.rel_tol,
                                                 odeint::runge_kutta_dopri5<State>());
        // A small first step: a first trial step of the full sample spacing from a stiff start
        // can overflow, and a NaN error estimate would not be rejected by the controller.
        odeint::integrate_times(stepper, system, x, times.begin(), times.end(),
                                std::min(options.dt, 1e-3), observe);
      }
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      std::ostringstream message;
      message << "rollout: trajectory " << j << ": integrator failed after t = " << last_time
              << ": " << e.what();
      throw Error(message.str());
    }
    if (k != num_samples) {
      std::ostringstream message;
      message << "rollout: trajectory " << j << ": integrator produced " << k << " of "
              << num_samples << " samples";
      throw Error(message.str());
    }
  }
  return trajectories;
}

std::string Point(const Eigen::Ref<const Eigen::VectorXd>& p) {
  std::string text = "(";
  for (Eigen::Index i = 0; i < p.size(); ++i) text += (i ? ", " : "") + ShortestNumber(p[i]);
  return text + ")";
}

// Columns of base-system samples per batched forward pass: a few MB, however many trajectories.
constexpr Eigen::Index kExactBatchColumns = Eigen::Index{1} << 18;

// x(t) = F(phi_t(F^-1(x0))) in the surface frame: F acts on the normalised plane (x, z), the
// normal coordinate y decays as e^(-alpha t) in any units.
std::vector<Trajectory> ExactRollout(const Policy& policy, const Eigen::Matrix3Xd& starts_S,
                                     const RolloutOptions& options) {
  constexpr auto kMethod = RolloutOptions::Method::kExact;
  const std::vector<double> times = TimeGrid(options.duration, options.dt);
  const auto num_samples = static_cast<Eigen::Index>(times.size());
  const Eigen::Index num_starts = starts_S.cols();
  const Normalisation& norm = policy.model().normalisation;
  const CouplingInn& inn = policy.inn();
  const BaseSystem& base = policy.base();

  // The starts in the normalised plane, through F^-1 in one batch, and back through F to check
  // that F is invertible there in double precision.
  Eigen::Matrix2Xd u0(2, num_starts);
  for (Eigen::Index j = 0; j < num_starts; ++j) {
    if (!starts_S.col(j).allFinite()) ThrowNonFinite(j, 0.0, kMethod);
    u0(0, j) = (starts_S(0, j) - norm.centre.x()) / norm.scale;
    u0(1, j) = (starts_S(2, j) - norm.centre.y()) / norm.scale;
  }
  const auto unusable = [&](Eigen::Index j, const std::string& why) {
    std::ostringstream message;
    message << "rollout: trajectory " << j << ": its start " << Point(starts_S.col(j))
            << " cannot be mapped to the base system: " << why;
    throw Error(message.str());
  };
  for (Eigen::Index j = 0; j < num_starts; ++j) {
    const double distance = std::hypot(u0(0, j), u0(1, j));
    if (!(distance <= kMaxImageMagnitude)) {
      unusable(j, "it is " + ShortestNumber(distance) +
                      " normalised units from the sketch's centre, farther than the model's "
                      "range of " +
                      ShortestNumber(kMaxImageMagnitude));
    }
  }
  const Eigen::Matrix2Xd y0 = inn.Inverse(u0);
  const Eigen::Matrix2Xd back = inn.Forward(y0);
  for (Eigen::Index j = 0; j < num_starts; ++j) {
    if (!y0.col(j).allFinite()) {
      unusable(j, "F^-1" + Point(u0.col(j)) + " is not finite (normalised units)");
    }
    const double scale =
        std::max({1.0, std::hypot(u0(0, j), u0(1, j)), std::hypot(y0(0, j), y0(1, j))});
    const double error = (back.col(j) - u0.col(j)).norm();
    if (!(error <= 1e-6 * scale)) {
      unusable(j, "F(F^-1" + Point(u0.col(j)) + ") = " + Point(back.col(j)) + " is " +
                      ShortestNumber(error) +
                      " away (normalised units): F is not invertible in double precision there");
    }
  }

  // The base flow's factors at each sample time are the same for every start.
  std::vector<BaseSystem::FlowFactors> factors(times.size());
  for (std::size_t k = 0; k < times.size(); ++k) factors[k] = base.FlowFactorsAt(times[k]);

  std::vector<Trajectory> trajectories(static_cast<std::size_t>(num_starts));
  const Eigen::Index per_batch = std::max<Eigen::Index>(1, kExactBatchColumns / num_samples);
  Eigen::Matrix2Xd planar;
  for (Eigen::Index first = 0; first < num_starts; first += per_batch) {
    const Eigen::Index count = std::min(per_batch, num_starts - first);
    planar.resize(2, count * num_samples);
    for (Eigen::Index c = 0; c < count; ++c) {
      const Eigen::Vector3d start_base(y0(0, first + c), 0.0, y0(1, first + c));
      for (Eigen::Index k = 0; k < num_samples; ++k) {
        const Eigen::Vector3d y = base.Flow(start_base, factors[static_cast<std::size_t>(k)]);
        planar(0, c * num_samples + k) = y.x();
        planar(1, c * num_samples + k) = y.z();
      }
    }
    const Eigen::Matrix2Xd images = inn.Forward(planar);
    for (Eigen::Index c = 0; c < count; ++c) {
      const Eigen::Index j = first + c;
      Trajectory& trajectory = trajectories[static_cast<std::size_t>(j)];
      trajectory.t = Eigen::Map<const Eigen::VectorXd>(times.data(), num_samples);
      trajectory.x.resize(3, num_samples);
      for (Eigen::Index k = 0; k < num_samples; ++k) {
        const Eigen::Index i = c * num_samples + k;
        trajectory.x(0, k) = norm.centre.x() + norm.scale * images(0, i);
        trajectory.x(1, k) = factors[static_cast<std::size_t>(k)].normal_decay * starts_S(1, j);
        trajectory.x(2, k) = norm.centre.y() + norm.scale * images(1, i);
        if (!trajectory.x.col(k).allFinite())
          ThrowNonFinite(j, times[static_cast<std::size_t>(k)], kMethod);
      }
      // The exact value at t = 0 is the start itself; F(F^-1(x0)) only adds rounding.
      trajectory.x.col(0) = starts_S.col(j);
    }
  }
  return trajectories;
}

}  // namespace

bool RolloutOptions::IsValid(std::string* why) const {
  std::string reason;
  if (!std::isfinite(duration) || !(duration > 0.0)) {
    reason = "duration must be a positive number";
  } else if (!std::isfinite(dt) || !(dt > 0.0)) {
    reason = "dt must be a positive number";
  } else if (duration / dt > 1e8) {
    reason = "duration / dt exceeds 1e8 samples";
  } else if (method == Method::kDopri5 && (!std::isfinite(abs_tol) || !(abs_tol > 0.0) ||
                                           !std::isfinite(rel_tol) || !(rel_tol > 0.0))) {
    reason = "abs_tol and rel_tol must be positive numbers";
  }
  if (why != nullptr) *why = reason;
  return reason.empty();
}

const char* ToString(RolloutOptions::Method method) {
  switch (method) {
    case RolloutOptions::Method::kRk4:
      return "rk4";
    case RolloutOptions::Method::kDopri5:
      return "dopri5";
    case RolloutOptions::Method::kExact:
      return "exact";
  }
  return "unknown";
}

RolloutOptions::Method RolloutMethodFromString(const std::string& name) {
  if (name == "rk4") return RolloutOptions::Method::kRk4;
  if (name == "dopri5") return RolloutOptions::Method::kDopri5;
  if (name == "exact") return RolloutOptions::Method::kExact;
  throw InputError("unknown integration method '" + name + "': expected exact, rk4 or dopri5");
}

std::vector<Trajectory> Rollout(const VectorField& field, const Eigen::Matrix3Xd& starts,
                                const RolloutOptions& options) {
  if (options.world) {
    throw InputError("rollout options: 'world' needs a policy (a plain vector field has no frame)");
  }
  if (options.method == RolloutOptions::Method::kExact) {
    throw InputError(
        "rollout options: method 'exact' needs a model (its flow is F(phi_t(F^-1(x0))) through "
        "the model's network); a plain vector field has no closed-form flow: use rk4 or dopri5");
  }
  return RolloutImpl(field, starts, options);
}

std::vector<Trajectory> Rollout(const Policy& policy, const Eigen::Matrix3Xd& starts,
                                const RolloutOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("rollout options: " + why);
  const auto in_surface_frame = [&](const Eigen::Matrix3Xd& starts_S) {
    if (options.method == RolloutOptions::Method::kExact) {
      return ExactRollout(policy, starts_S, options);
    }
    PolicyWorkspace ws = policy.MakeWorkspace();
    const VectorField field = [&policy, &ws](const Eigen::Vector3d& p_S) {
      return policy.Velocity(p_S, ws);
    };
    return RolloutImpl(field, starts_S, options);
  };
  if (!options.world) return in_surface_frame(starts);
  // A rigid change of frame commutes with the flow: integrate in S, report in W.
  const Eigen::Isometry3d& X_WS = policy.model().X_WS;
  std::vector<Trajectory> trajectories = in_surface_frame(X_WS.inverse() * starts);
  for (std::size_t j = 0; j < trajectories.size(); ++j) {
    Trajectory& trajectory = trajectories[j];
    trajectory.x = X_WS * trajectory.x;
    // Finite in S can still overflow in W (a rotation adds coordinates of up to DBL_MAX).
    for (Eigen::Index k = 0; k < trajectory.x.cols(); ++k) {
      if (!trajectory.x.col(k).allFinite()) {
        std::ostringstream message;
        message << "rollout: trajectory " << j << " is not finite in world coordinates at t = "
                << trajectory.t[k] << " (the state overflows)";
        throw Error(message.str());
      }
    }
  }
  return trajectories;
}

}  // namespace sddt
