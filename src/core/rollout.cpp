// Rollouts with Boost.Odeint: classic RK4 at the sample spacing, or Dormand-Prince 5(4) with
// step-size control and dense output interpolated at the sample times.
#include "sddt/rollout.hpp"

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
  return method == RolloutOptions::Method::kRk4 ? "rk4" : "dopri5";
}

RolloutOptions::Method RolloutMethodFromString(const std::string& name) {
  if (name == "rk4") return RolloutOptions::Method::kRk4;
  if (name == "dopri5") return RolloutOptions::Method::kDopri5;
  throw InputError("unknown integration method '" + name + "': expected rk4 or dopri5");
}

std::vector<Trajectory> Rollout(const VectorField& field, const Eigen::Matrix3Xd& starts,
                                const RolloutOptions& options) {
  if (options.world) {
    throw InputError("rollout options: 'world' needs a policy (a plain vector field has no frame)");
  }
  return RolloutImpl(field, starts, options);
}

std::vector<Trajectory> Rollout(const Policy& policy, const Eigen::Matrix3Xd& starts,
                                const RolloutOptions& options) {
  PolicyWorkspace ws = policy.MakeWorkspace();
  const VectorField field = [&policy, &ws](const Eigen::Vector3d& p_S) {
    return policy.Velocity(p_S, ws);
  };
  if (!options.world) return RolloutImpl(field, starts, options);
  // A rigid change of frame commutes with the flow: integrate in S, report in W.
  const Eigen::Isometry3d& X_WS = policy.model().X_WS;
  const Eigen::Matrix3Xd starts_S = X_WS.inverse() * starts;
  std::vector<Trajectory> trajectories = RolloutImpl(field, starts_S, options);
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
