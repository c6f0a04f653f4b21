#pragma once
// Stepwise execution of a policy on a kinematic arm: the tool point follows the policy's velocity
// field (world frame, through the model's X_WS), the tool axis is servoed onto the surface normal
// pointing into the surface, and the joints move inside their position, velocity and acceleration
// limits.
//
// The controller, at every step of dt = 1 / rate_hz (default 500 Hz):
//  1. p = tool point, z_T = tool axis (forward kinematics); v = s f(p), the policy's velocity in
//     world scaled by the speed factor s (below). No position feedback is added: f is itself the
//     feedback (it is evaluated where the tool is, and its cycle attracts), so a tool that lags
//     the field is pulled back onto the cycle by the field, not toward a time-indexed reference.
//  2. Orientation: n = -y_S in world, the normal into the surface. Only the axis is servoed:
//     omega = k_R theta a, with theta the angle from z_T to n and a = z_T x n / |z_T x n|. The
//     rotation about the tool axis is left free: the task is 5-D (v and the two components of
//     omega perpendicular to z_T), which leaves a 7-joint arm two redundant degrees of freedom.
//  3. Damped least squares, qd = J^T (J J^T + lambda^2 I)^-1 twist, with lambda^2 =
//     lambda_max^2 (1 - w / w_0)^2 when the manipulability w = sqrt(det(J J^T)) falls below w_0
//     (Nakamura and Hanafusa): exact away from singularities, bounded near them. Plus the
//     null-space term (I - J^+ J) (-k_0 grad H), H = sum_i ((q_i - mid_i) / range_i)^2 / 2,
//     which keeps the joints toward the middle of their ranges without disturbing the task.
//  4. Limits, never exceeded: qd is scaled uniformly (direction kept) so that every |qd_i| is
//     within its velocity limit and the braking bound min(sqrt(a_i d_i), d_i / dt) toward the
//     position limit d_i away (a_i the acceleration limit, so the joint can always stop, at half
//     its acceleration limit, before the limit); then the change from the previous step is
//     scaled uniformly so that |qd_i - qd_prev_i| <= a_i dt. Scaling makes the tool lag the field
//     (reported). A joint that the acceleration scaling left above its braking bound is clamped
//     to it (that never needs more than a_i dt of deceleration; counted in the report). Then
//     q += qd dt (explicit Euler; at 500 Hz the step error on a 0.4 m cycle at 0.2 m/s is about
//     0.1 mm, below the 1 mm tracking target).
//
// Speed: the field is rescaled by a positive constant s, f_s = s f, a positive time rescaling:
// its orbits, its limit cycle and the Floquet multipliers of the cycle are those of f (the period
// is divided by s and the exponents multiplied by s, which leaves every multiplier exp(lambda T)
// unchanged), so the model's stability certificate holds for the executed field. s is chosen so
// that the mean speed along the learned cycle (its length over its period) is speed_m_per_s.
//
// Push: at push_time_s the joints are displaced so that the tool point moves by push_W (world,
// metres) with its orientation kept (the arm is pushed, not commanded: damped least-squares
// position IK to the displaced pose from the current joints, inside the position limits); the
// joint velocities are kept, and the controller carries on from the displaced state.
//
// Refusals (sddt::InputError, never a silent stall): options that are not valid; start joints
// outside the limits; a point of the learned cycle farther from the arm's base than its reach
// (the message names the point); and during the run, an arm that cannot follow for longer than
// stall_time_s: either the damped least-squares solution misses more than half of the commanded
// task velocity (a singularity: the message gives the manipulability), or a joint's braking bound
// at its position limit scales the whole step below 1e-3 (the message names the joint and the
// limit), always with the time and the tool point. Scaling by the velocity and acceleration
// limits alone is a lag, not a refusal: a start far off the cycle, where the field is fast, is
// slowed, not refused.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sddt/arm.hpp"
#include "sddt/policy.hpp"

namespace sddt {

struct ExecutionOptions {
  double duration_s = 0.0;  // must be set (> 0)
  // 500 Hz: half Franka's 1 kHz control rate, enough for the 0.1 mm step error above, and a step
  // (about 10 us: bench/results/robot/) far inside its 2 ms.
  double rate_hz = 500.0;
  // Mean tangential speed along the learned cycle, m/s; <= 0 runs the field as it is (s = 1).
  double speed_m_per_s = 0.0;
  // Start joints; empty: the arm's default_joints().
  Eigen::VectorXd start_joints;
  // A push: at push_time_s (>= 0, < duration_s) the tool is displaced by push_W (world, m).
  bool push = false;
  double push_time_s = 0.0;
  Eigen::Vector3d push_W = Eigen::Vector3d::Zero();
  // The sketch in sketch units (the model's units, taken as metres), closed; optional: the report
  // then gives the tool path's Hausdorff distance to it.
  Eigen::Matrix2Xd sketch;

  double orientation_gain = 5.0;      // k_R, 1/s
  double null_space_gain = 1.0;       // k_0, 1/s
  double damping_max = 0.05;          // lambda_max
  double manipulability_threshold = 0.01;  // w_0
  double contact_tolerance_m = 1e-3;  // contact: |y_S| below this
  double on_cycle_tolerance_m = 1e-3;  // back on the cycle after a push: within this of it
  double stall_time_s = 0.25;
  int cycle_samples = 2048;  // of the learned cycle, for the distances and the reach check
  // Most steps a run may take (duration_s * rate_hz), to bound the output.
  static constexpr double kMaxSteps = 2e6;

  bool IsValid(std::string* why) const;
};

struct ExecutionReport {
  enum class Status { kNotRun, kCompleted };
  Status status = Status::kNotRun;
  std::string message = "Execute was not called";
  int steps = -1;
  double dt_s = -1.0;
  double speed_scale = -1.0;               // s
  double mean_cycle_speed_m_per_s = -1.0;  // of s f along the learned cycle
  double period_s = -1.0;                  // of the learned cycle under s f
  // First time |y_S| < contact_tolerance_m; -1 when never.
  double time_to_contact_s = -1.0;
  // After contact (-1 without contact): the largest distance from the tool path to the learned
  // cycle, the Hausdorff distance between them (large when the run after contact is shorter than
  // one period), and the same to the sketch (-1 without a sketch). Metres.
  double max_distance_to_cycle_m = -1.0;
  double hausdorff_to_cycle_m = -1.0;
  double hausdorff_to_sketch_m = -1.0;
  // The same, over the last period of the run only (the converged tracking error); -1 when the
  // run after contact is shorter than one period.
  double last_period_max_distance_to_cycle_m = -1.0;
  double last_period_hausdorff_to_cycle_m = -1.0;
  double max_orientation_error_deg = -1.0;  // after contact, of the tool axis from the normal
  double final_orientation_error_deg = -1.0;
  // Smallest margins over the run: position (rad or m, to the nearer limit), velocity and
  // acceleration (fractions of the limit: 1 - |qd| / qd_max), each with its joint.
  double min_position_margin = -1.0;
  std::string min_position_margin_joint;
  double min_velocity_margin = -1.0;
  std::string min_velocity_margin_joint;
  double min_acceleration_margin = -1.0;
  std::string min_acceleration_margin_joint;
  double min_manipulability = -1.0;
  // Steps whose velocity the limits scaled down (the tool then lags the field), the smallest
  // scale, and the steps where a joint was clamped to its braking bound.
  int scaled_steps = -1;
  double min_scale = -1.0;
  int braking_clamps = -1;
  // With a push: the tool's displacement (m), and the time from the push until the tool is
  // within on_cycle_tolerance_m of the learned cycle for the rest of the run (-1: never).
  double push_displacement_m = -1.0;
  double time_back_on_cycle_s = -1.0;

  std::string BriefReport() const;
};

struct ExecutionResult {
  std::vector<std::string> joint_names;
  Eigen::VectorXd time_s;       // time from start of each point
  Eigen::MatrixXd positions;    // dof x points
  Eigen::MatrixXd velocities;   // dof x points (the velocity commanded from that point on)
  Eigen::Matrix3Xd tool_path_W;  // the tool point at each time, world
  ExecutionReport report;
};

// One control step at a time (what Execute runs, and what a real control loop would call): the
// commanded joint velocity for the state (q, qd_prev). Builds its workspaces once; Compute
// allocates nothing. Not thread-safe: one per control thread.
class ExecutionController {
 public:
  // Throws sddt::InputError for options that are not valid or a policy whose cycle has no speed.
  ExecutionController(const Policy& policy, const Arm& arm, const ExecutionOptions& options);
  ExecutionController(const ExecutionController&) = delete;
  ExecutionController& operator=(const ExecutionController&) = delete;
  ~ExecutionController();

  struct StepInfo {
    Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();  // the tool pose at q
    Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  // the scaled field at the tool point
    double orientation_error_rad = 0.0;
    double manipulability = 0.0;  // of the 5-D task Jacobian
    double ik_error_ratio = 0.0;  // |J qd_ik - twist| / |twist|, before the limits
    double velocity_scale = 1.0;  // the uniform velocity scaling (1: not scaled)
    double acceleration_scale = 1.0;  // the uniform scaling of the change of velocity
    int braking_clamps = 0;       // joints clamped to their braking bound
    int pinned_joint = -1;        // a joint whose position limit set velocity_scale, or -1
    bool field_finite = true;
  };
  // The commanded joint velocity. qd_ik (if non-null) receives the damped least-squares solution
  // before the limits (task plus null space).
  const Eigen::VectorXd& Compute(const Eigen::VectorXd& q, const Eigen::VectorXd& qd_prev,
                                 StepInfo* info, Eigen::VectorXd* qd_ik = nullptr);
  double speed_scale() const { return speed_scale_; }
  double mean_cycle_speed() const { return mean_cycle_speed_; }  // of the unscaled field
  double dt() const { return 1.0 / options_.rate_hz; }
  // The inward normal -y_S in world.
  const Eigen::Vector3d& inward_normal_W() const { return n_W_; }

 private:
  struct Scratch;
  const Policy& policy_;
  const Arm& arm_;
  ExecutionOptions options_;
  double speed_scale_ = 1.0, mean_cycle_speed_ = 0.0;
  Eigen::Vector3d n_W_;
  std::unique_ptr<Scratch> scratch_;
};

// Runs the controller above for options.duration_s. Throws sddt::InputError as described.
ExecutionResult Execute(const Policy& policy, const Arm& arm, const ExecutionOptions& options);

// The mean speed of the policy's field (unscaled) along its learned cycle: length / period.
double MeanCycleSpeed(const Policy& policy, int samples = 2048);

// JSON shaped like trajectory_msgs/JointTrajectory, plus the tool path and the report:
// {"joint_names": [...], "points": [{"positions", "velocities", "time_from_start"}],
//  "tool_path": [[x, y, z], ...], "report": {...}}; time_from_start in seconds.
std::string ExecutionToJson(const ExecutionResult& result);
// CSV: header time,q1..qn,qd1..qdn,x,y,z (the tool point in world), one row per point.
std::string ExecutionToCsv(const ExecutionResult& result);
std::string ReportToJson(const ExecutionReport& report);

}  // namespace sddt
