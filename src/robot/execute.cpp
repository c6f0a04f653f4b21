// The execution controller (sddt/execute.hpp): field velocity at the tool, the tool axis servoed
// onto the inward normal, damped least squares with null-space joint-limit avoidance, limits
// enforced by uniform scaling; and the run with its report.
#include "sddt/execute.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "sddt/error.hpp"

namespace sddt {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string Vec(const Eigen::Vector3d& p) {
  std::ostringstream out;
  out.precision(4);
  out << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return out.str();
}

double ClosedLength(const Eigen::Matrix2Xd& c) {
  double length = 0.0;
  for (Eigen::Index i = 0; i < c.cols(); ++i) length += (c.col((i + 1) % c.cols()) - c.col(i)).norm();
  return length;
}

double SegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Distance from p to the polyline through the columns of `poly` (closed: back to the first).
double PolylineDistance(const Eigen::Vector3d& p, const Eigen::Matrix3Xd& poly, bool closed) {
  const Eigen::Index n = poly.cols();
  if (n == 1) return (poly.col(0) - p).norm();
  double best = std::numeric_limits<double>::infinity();
  const Eigen::Index segments = closed ? n : n - 1;
  for (Eigen::Index i = 0; i < segments; ++i) {
    best = std::min(best, SegmentDistance(p, poly.col(i), poly.col((i + 1) % n)));
  }
  return best;
}

// Largest distance from the points of `a` to the polyline `b`.
double Directed(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b, bool b_closed) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < a.cols(); ++i) worst = std::max(worst, PolylineDistance(a.col(i), b, b_closed));
  return worst;
}

Eigen::Matrix3Xd PlanarToSurface(const Eigen::Matrix2Xd& c) {
  Eigen::Matrix3Xd p(3, c.cols());
  p.row(0) = c.row(0);
  p.row(1).setZero();
  p.row(2) = c.row(1);
  return p;
}

// A unit vector perpendicular to the unit vector z.
Eigen::Vector3d Perpendicular(const Eigen::Vector3d& z) {
  const Eigen::Vector3d other =
      std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return z.cross(other).normalized();
}

// The rotation vector (axis times angle) taking the unit vector a onto the unit vector b.
Eigen::Vector3d AxisError(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double* angle) {
  const Eigen::Vector3d cross = a.cross(b);
  const double s = cross.norm();
  *angle = std::atan2(s, a.dot(b));
  if (s > 1e-12) return *angle * cross / s;
  if (*angle < 1.0) return Eigen::Vector3d::Zero();
  return *angle * Perpendicular(a);  // opposite: any axis perpendicular to a
}

std::string FormatSeconds(double t) {
  std::ostringstream out;
  out.precision(4);
  out << t;
  return out.str();
}

}  // namespace

bool ExecutionOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (!(duration_s > 0.0) || !std::isfinite(duration_s)) return fail("duration_s must be > 0");
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) return fail("rate_hz must be > 0");
  if (!(duration_s * rate_hz <= kMaxSteps)) {
    return fail("duration_s * rate_hz is " + ShortestNumber(duration_s * rate_hz) +
                " steps; at most " + ShortestNumber(kMaxSteps) + " are allowed");
  }
  if (duration_s * rate_hz < 1.0) return fail("duration_s * rate_hz must be at least one step");
  if (!std::isfinite(speed_m_per_s)) return fail("speed_m_per_s must be finite");
  if (!start_joints.allFinite()) return fail("start_joints must be finite");
  if (push) {
    if (!(push_time_s >= 0.0 && push_time_s < duration_s)) {
      return fail("push_time_s must be in [0, duration_s)");
    }
    if (!push_W.allFinite()) return fail("push_W must be finite");
  }
  if (sketch.cols() == 1 || !sketch.allFinite()) {
    return fail("sketch must be empty or have at least 2 finite points");
  }
  for (double gain : {orientation_gain, null_space_gain, damping_max}) {
    if (!(gain >= 0.0) || !std::isfinite(gain)) return fail("gains and damping must be >= 0");
  }
  if (!(manipulability_threshold > 0.0)) return fail("manipulability_threshold must be > 0");
  if (!(contact_tolerance_m > 0.0) || !(on_cycle_tolerance_m > 0.0)) {
    return fail("the tolerances must be > 0");
  }
  if (!(stall_time_s > 0.0)) return fail("stall_time_s must be > 0");
  if (cycle_samples < 8 || cycle_samples > 100000) return fail("cycle_samples must be in [8, 100000]");
  return true;
}

double MeanCycleSpeed(const Policy& policy, int samples) {
  return ClosedLength(policy.LimitCycle(samples)) / policy.Period();
}

struct ExecutionController::Scratch {
  Scratch(const Arm& arm, const Policy& policy)
      : arm_ws(arm.MakeWorkspace()), policy_ws(policy.MakeWorkspace()) {
    const int n = arm.dof();
    J6.resize(6, n);
    J5.resize(5, n);
    qd.resize(n);
    qd_ik.resize(n);
    qd_cmd.resize(n);
    grad.resize(n);
    bound.resize(n);
  }
  ArmWorkspace arm_ws;
  PolicyWorkspace policy_ws;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J6;
  Eigen::Matrix<double, 5, Eigen::Dynamic> J5;
  Eigen::VectorXd qd, qd_ik, qd_cmd, grad, bound;
};

ExecutionController::ExecutionController(const Policy& policy, const Arm& arm,
                                         const ExecutionOptions& options)
    : policy_(policy), arm_(arm), options_(options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("execution options: " + why);
  mean_cycle_speed_ = MeanCycleSpeed(policy, options.cycle_samples);
  if (!(mean_cycle_speed_ > 0.0) || !std::isfinite(mean_cycle_speed_)) {
    throw InputError("the model's learned cycle has no speed to rescale");
  }
  speed_scale_ = options.speed_m_per_s > 0.0 ? options.speed_m_per_s / mean_cycle_speed_ : 1.0;
  n_W_ = -(policy.model().X_WS.linear().col(1));
  scratch_ = std::make_unique<Scratch>(arm, policy);
}

ExecutionController::~ExecutionController() = default;

const Eigen::VectorXd& ExecutionController::Compute(const Eigen::VectorXd& q,
                                                    const Eigen::VectorXd& qd_prev, StepInfo* info,
                                                    Eigen::VectorXd* qd_ik_out) {
  Scratch& s = *scratch_;
  const JointLimits& lim = arm_.limits();
  const int n = arm_.dof();
  const double dt = 1.0 / options_.rate_hz;

  // 1. Tool pose and the field there.
  info->X_WT = arm_.ToolPoseAndJacobian(q, s.arm_ws, &s.J6);
  const Eigen::Vector3d p = info->X_WT.translation();
  const Eigen::Vector3d z = info->X_WT.linear().col(2);
  Eigen::Vector3d v = speed_scale_ * policy_.VelocityWorld(p, s.policy_ws);
  info->field_finite = v.allFinite();
  if (!info->field_finite) v.setZero();
  info->v_W = v;

  // 2. The tool axis onto the inward normal; the rotation about the axis is free.
  const Eigen::Vector3d omega = options_.orientation_gain * AxisError(z, n_W_, &info->orientation_error_rad);
  const Eigen::Vector3d e1 = Perpendicular(z), e2 = z.cross(e1);

  // 3. 5-D task: v and the components of omega perpendicular to z.
  s.J5.topRows<3>() = s.J6.topRows<3>();
  s.J5.row(3).noalias() = e1.transpose() * s.J6.bottomRows<3>();
  s.J5.row(4).noalias() = e2.transpose() * s.J6.bottomRows<3>();
  Eigen::Matrix<double, 5, 1> twist;
  twist << v, e1.dot(omega), e2.dot(omega);
  Eigen::Matrix<double, 5, 5> A;
  A.noalias() = s.J5 * s.J5.transpose();
  info->manipulability = std::sqrt(std::max(A.determinant(), 0.0));
  double lambda2 = 0.0;
  if (info->manipulability < options_.manipulability_threshold) {
    const double f = 1.0 - info->manipulability / options_.manipulability_threshold;
    lambda2 = options_.damping_max * options_.damping_max * f * f;
  }
  A.diagonal().array() += lambda2;
  const Eigen::LDLT<Eigen::Matrix<double, 5, 5>> ldlt(A);
  const Eigen::Matrix<double, 5, 1> y = ldlt.solve(twist);
  s.qd.noalias() = s.J5.transpose() * y;
  const double twist_norm = twist.norm();
  const Eigen::Matrix<double, 5, 1> achieved_ik = s.J5 * s.qd;
  info->ik_error_ratio = twist_norm > 1e-9 ? (achieved_ik - twist).norm() / twist_norm : 0.0;
  // Null space: toward the middle of every joint's range, at null_space_gain rad/s per half-range.
  for (int i = 0; i < n; ++i) {
    const double mid = 0.5 * (lim.q_min[i] + lim.q_max[i]);
    const double half = 0.5 * (lim.q_max[i] - lim.q_min[i]);
    s.grad[i] = -options_.null_space_gain * (q[i] - mid) / half;
  }
  const Eigen::Matrix<double, 5, 1> Jg = s.J5 * s.grad;
  const Eigen::Matrix<double, 5, 1> yg = ldlt.solve(Jg);
  s.qd += s.grad;
  s.qd.noalias() -= s.J5.transpose() * yg;
  if (qd_ik_out) *qd_ik_out = s.qd;

  // 4. Limits. Uniform velocity scaling against the velocity limit and the braking bound.
  double scale = 1.0;
  info->pinned_joint = -1;
  for (int i = 0; i < n; ++i) {
    const double d = std::max(s.qd[i] > 0.0 ? lim.q_max[i] - q[i] : q[i] - lim.q_min[i], 0.0);
    const double brake = std::min(std::sqrt(lim.qdd_max[i] * d), d / dt);
    // A hair inside the limits, so that rounding never puts a step on the wrong side of them.
    s.bound[i] = std::min(lim.qd_max[i], brake) * (1 - 1e-12);
    const double speed = std::abs(s.qd[i]);
    // A joint barely moving toward its limit is left to the clamp below, so that rounding noise
    // at a limit does not stop the arm.
    if (speed > 1e-6 && speed * scale > s.bound[i]) {
      scale = s.bound[i] / speed;
      info->pinned_joint = s.bound[i] < lim.qd_max[i] ? i : -1;
    }
  }
  if (scale >= 1.0) info->pinned_joint = -1;
  info->velocity_scale = scale;
  s.qd *= scale;
  // Uniform scaling of the change of velocity against the acceleration limit.
  double accel_scale = 1.0;
  for (int i = 0; i < n; ++i) {
    const double change = std::abs(s.qd[i] - qd_prev[i]);
    const double allowed = lim.qdd_max[i] * dt * (1 - 1e-12);
    if (change * accel_scale > allowed) accel_scale = allowed / change;
  }
  info->acceleration_scale = accel_scale;
  s.qd_cmd = qd_prev + accel_scale * (s.qd - qd_prev);
  // The braking bound in the direction the joint now moves (a_i dt of deceleration suffices).
  info->braking_clamps = 0;
  for (int i = 0; i < n; ++i) {
    const double d = std::max(s.qd_cmd[i] > 0.0 ? lim.q_max[i] - q[i] : q[i] - lim.q_min[i], 0.0);
    const double brake = std::min(std::sqrt(lim.qdd_max[i] * d), d / dt);
    if (std::abs(s.qd_cmd[i]) > brake) {
      s.qd_cmd[i] = std::copysign(brake, s.qd_cmd[i]);
      ++info->braking_clamps;
    }
  }
  return s.qd_cmd;
}

ExecutionResult Execute(const Policy& policy, const Arm& arm, const ExecutionOptions& options) {
  ExecutionController controller(policy, arm, options);
  const JointLimits& lim = arm.limits();
  const int n = arm.dof();
  const double dt = controller.dt();
  const Eigen::Isometry3d& X_WS = policy.model().X_WS;
  const Eigen::Isometry3d X_SW = X_WS.inverse();

  Eigen::VectorXd q = options.start_joints.size() > 0 ? options.start_joints : arm.default_joints();
  arm.CheckJoints(q, "the start joints");

  // Reachability of the learned cycle, before any motion.
  const Eigen::Matrix3Xd cycle_S = PlanarToSurface(policy.LimitCycle(options.cycle_samples));
  const Eigen::Vector3d base_W = arm.X_WB().translation();
  for (Eigen::Index i = 0; i < cycle_S.cols(); ++i) {
    const Eigen::Vector3d p_W = X_WS * Eigen::Vector3d(cycle_S.col(i));
    const double distance = (p_W - base_W).norm();
    if (distance > arm.reach()) {
      throw InputError("the learned cycle is out of the arm's reach: its point " + std::to_string(i) +
                       " of " + std::to_string(cycle_S.cols()) + " at world " + Vec(p_W) + " is " +
                       FormatSeconds(distance) + " m from the base of " + arm.name() + " at " +
                       Vec(base_W) + ", beyond its reach of " + FormatSeconds(arm.reach()) +
                       " m (the sum of its link lengths)");
    }
  }

  const int points = static_cast<int>(std::llround(options.duration_s * options.rate_hz)) + 1;
  ExecutionResult result;
  result.joint_names = arm.joint_names();
  result.time_s.resize(points);
  result.positions.resize(n, points);
  result.velocities.resize(n, points);
  result.tool_path_W.resize(3, points);
  Eigen::VectorXd orientation_error(points);
  ExecutionReport& report = result.report;
  report.dt_s = dt;
  report.speed_scale = controller.speed_scale();
  report.mean_cycle_speed_m_per_s = controller.mean_cycle_speed() * controller.speed_scale();
  report.period_s = policy.Period() / controller.speed_scale();
  report.min_position_margin = std::numeric_limits<double>::infinity();
  report.min_velocity_margin = std::numeric_limits<double>::infinity();
  report.min_acceleration_margin = std::numeric_limits<double>::infinity();
  report.min_manipulability = std::numeric_limits<double>::infinity();
  report.scaled_steps = 0;
  report.min_scale = 1.0;
  report.braking_clamps = 0;

  Eigen::VectorXd qd_prev = Eigen::VectorXd::Zero(n);
  ExecutionController::StepInfo info;
  bool pushed = false;
  int push_index = -1;
  double stall_ik = 0.0, stall_pinned = 0.0;
  for (int k = 0; k < points; ++k) {
    const double t = k * dt;
    if (options.push && !pushed && t >= options.push_time_s) {
      // The push: position IK to the displaced tool pose, orientation kept, within the limits.
      pushed = true;
      push_index = k;
      ArmWorkspace ws = arm.MakeWorkspace();
      Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, n);
      const Eigen::Isometry3d start = arm.ToolPose(q, ws);
      const Eigen::Vector3d target = start.translation() + options.push_W;
      double error = std::numeric_limits<double>::infinity();
      for (int iteration = 0; iteration < 500 && error > 1e-7; ++iteration) {
        const Eigen::Isometry3d X = arm.ToolPoseAndJacobian(q, ws, &J);
        Eigen::Matrix<double, 6, 1> e;
        e.head<3>() = target - X.translation();
        const Eigen::AngleAxisd R_error(start.linear() * X.linear().transpose());
        e.tail<3>() = R_error.angle() * R_error.axis();
        error = e.norm();
        Eigen::Matrix<double, 6, 6> JJ = J * J.transpose();
        JJ.diagonal().array() += 1e-4;
        Eigen::VectorXd dq = J.transpose() * JJ.ldlt().solve(e);
        const double step = dq.cwiseAbs().maxCoeff();
        if (step > 0.2) dq *= 0.2 / step;
        q = (q + dq).cwiseMax(lim.q_min).cwiseMin(lim.q_max);
      }
      const Eigen::Vector3d reached = arm.ToolPose(q, ws).translation();
      if ((reached - target).norm() > 1e-4) {
        throw InputError("the push at t = " + FormatSeconds(t) + " s by " + Vec(options.push_W) +
                         " m moves the tool from " + Vec(start.translation()) + " to " +
                         Vec(target) + ", which the arm cannot reach with its tool axis kept "
                         "(it gets within " + FormatSeconds((reached - target).norm()) + " m)");
      }
      report.push_displacement_m = (reached - start.translation()).norm();
    }
    const Eigen::VectorXd& qd = controller.Compute(q, qd_prev, &info);
    const Eigen::Vector3d p = info.X_WT.translation();
    if (!info.field_finite) {
      throw InputError("at t = " + FormatSeconds(t) + " s the policy's velocity at the tool point " +
                       Vec(p) + " (world) is not finite");
    }
    // Stalls: an IK that cannot follow (a singularity), or a joint pinned at its limit.
    const bool moving = info.v_W.norm() > 1e-6;
    stall_ik = (moving && info.ik_error_ratio > 0.5) ? stall_ik + dt : 0.0;
    stall_pinned = (moving && info.pinned_joint >= 0 && info.velocity_scale < 1e-3) ? stall_pinned + dt : 0.0;
    if (stall_ik > options.stall_time_s) {
      throw InputError("at t = " + FormatSeconds(t) + " s the arm cannot follow the policy at tool " +
                       "point " + Vec(p) + " (world): near a singularity (manipulability " +
                       FormatSeconds(info.manipulability) + ", the damped IK misses " +
                       FormatSeconds(100 * info.ik_error_ratio) + " % of the commanded motion for " +
                       FormatSeconds(stall_ik) + " s)");
    }
    if (stall_pinned > options.stall_time_s) {
      const int j = info.pinned_joint;
      const bool upper = qd[j] > 0.0 || q[j] > 0.5 * (lim.q_min[j] + lim.q_max[j]);
      throw InputError("at t = " + FormatSeconds(t) + " s the arm cannot follow the policy at tool " +
                       "point " + Vec(p) + " (world): joint '" + arm.joint_names()[static_cast<std::size_t>(j)] +
                       "' is pinned at its " + (upper ? "upper" : "lower") + " limit " +
                       ShortestNumber(upper ? lim.q_max[j] : lim.q_min[j]) + " (at " +
                       FormatSeconds(q[j]) + ") for " + FormatSeconds(stall_pinned) +
                       " s while the tool is commanded on");
    }
    result.time_s[k] = t;
    result.positions.col(k) = q;
    result.velocities.col(k) = qd;
    result.tool_path_W.col(k) = p;
    orientation_error[k] = info.orientation_error_rad;
    // Margins.
    for (int i = 0; i < n; ++i) {
      const std::string& name = arm.joint_names()[static_cast<std::size_t>(i)];
      const double position = std::min(q[i] - lim.q_min[i], lim.q_max[i] - q[i]);
      if (position < report.min_position_margin) {
        report.min_position_margin = position;
        report.min_position_margin_joint = name;
      }
      const double velocity = 1.0 - std::abs(qd[i]) / lim.qd_max[i];
      if (velocity < report.min_velocity_margin) {
        report.min_velocity_margin = velocity;
        report.min_velocity_margin_joint = name;
      }
      const double acceleration = 1.0 - std::abs(qd[i] - qd_prev[i]) / (dt * lim.qdd_max[i]);
      if (acceleration < report.min_acceleration_margin) {
        report.min_acceleration_margin = acceleration;
        report.min_acceleration_margin_joint = name;
      }
    }
    report.min_manipulability = std::min(report.min_manipulability, info.manipulability);
    const double step_scale = info.velocity_scale * info.acceleration_scale;
    if (step_scale < 1.0) {
      ++report.scaled_steps;
      report.min_scale = std::min(report.min_scale, step_scale);
    }
    report.braking_clamps += info.braking_clamps;
    // Explicit Euler, never past a position limit (the braking bound makes this a no-op).
    q = (q + dt * qd).cwiseMax(lim.q_min).cwiseMin(lim.q_max);
    qd_prev = qd;
  }

  // The report: contact, tracking, orientation, push recovery.
  Eigen::Matrix3Xd path_S(3, points);
  for (int k = 0; k < points; ++k) path_S.col(k) = X_SW * Eigen::Vector3d(result.tool_path_W.col(k));
  int contact = -1;
  for (int k = 0; k < points && contact < 0; ++k) {
    if (std::abs(path_S(1, k)) < options.contact_tolerance_m) contact = k;
  }
  if (contact >= 0) {
    report.time_to_contact_s = result.time_s[contact];
    const Eigen::Matrix3Xd after = path_S.rightCols(points - contact);
    report.max_distance_to_cycle_m = Directed(after, cycle_S, true);
    report.hausdorff_to_cycle_m =
        std::max(report.max_distance_to_cycle_m, Directed(cycle_S, after, false));
    if (options.sketch.cols() >= 2) {
      const Eigen::Matrix3Xd sketch_S = PlanarToSurface(options.sketch);
      report.hausdorff_to_sketch_m =
          std::max(Directed(after, sketch_S, true), Directed(sketch_S, after, false));
    }
    const int period_points = static_cast<int>(std::ceil(report.period_s / dt)) + 1;
    if (points - contact >= period_points) {
      const Eigen::Matrix3Xd last = path_S.rightCols(period_points);
      report.last_period_max_distance_to_cycle_m = Directed(last, cycle_S, true);
      report.last_period_hausdorff_to_cycle_m = std::max(
          report.last_period_max_distance_to_cycle_m, Directed(cycle_S, last, false));
    }
    report.max_orientation_error_deg = orientation_error.tail(points - contact).maxCoeff() * 180 / kPi;
  }
  report.final_orientation_error_deg = orientation_error[points - 1] * 180 / kPi;
  if (pushed) {
    int last_off = push_index - 1;  // the last sample from the push on that is off the cycle
    for (int k = points - 1; k >= push_index; --k) {
      if (PolylineDistance(path_S.col(k), cycle_S, true) > options.on_cycle_tolerance_m) {
        last_off = k;
        break;
      }
    }
    if (last_off < points - 1) {
      report.time_back_on_cycle_s = result.time_s[last_off + 1] - result.time_s[push_index];
    }
  }
  report.steps = points;
  report.status = ExecutionReport::Status::kCompleted;
  report.message = "completed " + std::to_string(points) + " steps";
  return result;
}

std::string ExecutionReport::BriefReport() const {
  if (status == Status::kNotRun) return message;
  std::ostringstream out;
  out.precision(3);
  out << message << " at " << 1.0 / dt_s << " Hz; contact ";
  if (time_to_contact_s < 0) {
    out << "never";
  } else {
    out << "after " << time_to_contact_s << " s; tool path to the learned cycle: max "
        << max_distance_to_cycle_m * 1e3 << " mm, Hausdorff " << hausdorff_to_cycle_m * 1e3
        << " mm";
    if (last_period_max_distance_to_cycle_m >= 0) {
      out << " (last period: max " << last_period_max_distance_to_cycle_m * 1e3 << " mm)";
    }
    if (hausdorff_to_sketch_m >= 0) out << ", to the sketch " << hausdorff_to_sketch_m * 1e3 << " mm";
    out << "; orientation error <= " << max_orientation_error_deg << " deg";
  }
  out << "; smallest margins: position " << min_position_margin << " (" << min_position_margin_joint
      << "), velocity " << 100 * min_velocity_margin << " % (" << min_velocity_margin_joint
      << "), acceleration " << 100 * min_acceleration_margin << " % ("
      << min_acceleration_margin_joint << ")";
  if (scaled_steps > 0) out << "; " << scaled_steps << " steps scaled by the limits (smallest " << min_scale << ")";
  if (push_displacement_m >= 0) {
    out << "; pushed " << push_displacement_m * 1e3 << " mm, back on the cycle ";
    if (time_back_on_cycle_s >= 0) {
      out << "after " << time_back_on_cycle_s << " s";
    } else {
      out << "never";
    }
  }
  return out.str();
}

}  // namespace sddt
