// sddt::robot: the Panda's kinematics against published poses, URDF chains, the control step
// against finite differences, limits, tracking, pushes and refusals; and `sddt execute`.
#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sddt/arm.hpp"
#include "sddt/error.hpp"
#include "sddt/execute.hpp"
#include "sddt/floquet.hpp"
#include "sddt/model.hpp"
#include "sddt/plot.hpp"
#include "sddt/policy.hpp"
#include "testing/cli.hpp"
#include "testing/robot.hpp"
#include "testing/temp_dir.hpp"

namespace sddt {
namespace {

using testing::TableCircle;

const std::string kPandaUrdf = std::string(SDDT_SOURCE_DIR) + "/datasets/robots/panda.urdf";

// A 6-joint arm (a UR-like elbow arm with a spherical wrist), for the URDF path.
std::string SixJointUrdf(const std::string& joint3_limit =
                             "<limit lower=\"-2.9\" upper=\"2.9\" velocity=\"2.0\" effort=\"10\"/>") {
  auto joint = [](int i, const std::string& xyz, const std::string& rpy, const std::string& axis,
                  const std::string& limit) {
    return "<link name=\"l" + std::to_string(i) + "\"/><joint name=\"j" + std::to_string(i) +
           "\" type=\"revolute\"><parent link=\"l" + std::to_string(i - 1) +
           "\"/><child link=\"l" + std::to_string(i) + "\"/><origin xyz=\"" + xyz + "\" rpy=\"" +
           rpy + "\"/><axis xyz=\"" + axis + "\"/>" + limit + "</joint>";
  };
  const std::string limit = "<limit lower=\"-3\" upper=\"3\" velocity=\"2.5\" effort=\"10\"/>";
  return "<?xml version=\"1.0\"?><robot name=\"six\"><link name=\"l0\"/>" +
         joint(1, "0 0 0.3", "0 0 0", "0 0 1", limit) + joint(2, "0 0 0", "0 0 0", "0 1 0", limit) +
         joint(3, "0 0 0.4", "0 0 0", "0 1 0", joint3_limit) +
         joint(4, "0 0 0.35", "0 0 0", "0 0 1", limit) + joint(5, "0 0 0", "0 0 0", "0 1 0", limit) +
         joint(6, "0 0 0.1", "0 0 0", "0 0 1", limit) +
         "<link name=\"tool\"/><joint name=\"tool_joint\" type=\"fixed\"><parent link=\"l6\"/>"
         "<child link=\"tool\"/><origin xyz=\"0 0 0.05\" rpy=\"0 0 0\"/></joint></robot>";
}

Eigen::VectorXd RandomJoints(const Arm& arm, std::mt19937& rng, double inset = 0.05) {
  const JointLimits& lim = arm.limits();
  Eigen::VectorXd q(arm.dof());
  for (int i = 0; i < arm.dof(); ++i) {
    const double margin = inset * (lim.q_max[i] - lim.q_min[i]);
    q[i] = std::uniform_real_distribution<double>(lim.q_min[i] + margin, lim.q_max[i] - margin)(rng);
  }
  return q;
}

// Franka's published poses. At q = 0 the flange is at (0.088, 0, 0.926): a_4 - a_5 + a_7 = 0.088
// forward, d_1 + d_3 + d_5 - d_F = 0.333 + 0.316 + 0.384 - 0.107 up (the DH table of "Robot and
// interface specifications"). At the ready pose (0, -pi/4, 0, -3pi/4, 0, pi/2, pi/4) of Franka's
// examples, libfranka reports O_T_EE with the Franka Hand at (0.307, 0, 0.487), the tool pointing
// straight down: the flange 0.1034 m above it, at (0.307, 0, 0.590).
TEST(RobotArm, PandaForwardKinematicsMatchesPublishedPoses) {
  const Arm flange = Arm::Panda(Arm::PandaTool::kFlange);
  const Arm hand = Arm::Panda(Arm::PandaTool::kHandTcp);
  ASSERT_EQ(flange.dof(), 7);
  ArmWorkspace ws = flange.MakeWorkspace();
  const Eigen::Isometry3d X0 = flange.ToolPose(Eigen::VectorXd::Zero(7), ws);
  EXPECT_LT((X0.translation() - Eigen::Vector3d(0.088, 0.0, 0.926)).norm(), 1e-9);
  EXPECT_NEAR(X0.linear()(2, 2), -1.0, 1e-9);  // the flange points down at q = 0 too

  const Eigen::VectorXd ready = Arm::PandaReadyPose();
  const Eigen::Isometry3d X_flange = flange.ToolPose(ready, ws);
  ArmWorkspace ws_hand = hand.MakeWorkspace();
  const Eigen::Isometry3d X_hand = hand.ToolPose(ready, ws_hand);
  EXPECT_LT((X_flange.translation() - Eigen::Vector3d(0.307, 0.0, 0.590)).norm(), 1e-3)
      << X_flange.translation().transpose();
  EXPECT_LT((X_hand.translation() - Eigen::Vector3d(0.307, 0.0, 0.487)).norm(), 1e-3)
      << X_hand.translation().transpose();
  // Down, and O_T_EE's x axis along the world's x (libfranka's ready pose: diag(1, -1, -1)).
  EXPECT_LT((X_hand.linear() - Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix()).norm(), 1e-9);
  // The limits of the specification.
  EXPECT_DOUBLE_EQ(flange.limits().q_max[3], -0.0698);
  EXPECT_DOUBLE_EQ(flange.limits().qd_max[4], 2.61);
  EXPECT_DOUBLE_EQ(flange.limits().qdd_max[1], 7.5);
  // A base pose moves the tool with it.
  Arm moved = Arm::Panda(Arm::PandaTool::kFlange);
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.translation() << 1.0, 2.0, 0.5;
  X_WB.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  moved.set_X_WB(X_WB);
  ArmWorkspace ws_moved = moved.MakeWorkspace();
  EXPECT_LT((moved.ToolPose(ready, ws_moved).translation() - X_WB * X_flange.translation()).norm(),
            1e-12);
}

TEST(RobotArm, BundledUrdfMatchesThePanda) {
  const Arm urdf = Arm::FromUrdfFile(kPandaUrdf, "panda_link0", "panda_hand_tcp");
  const Arm panda = Arm::Panda(Arm::PandaTool::kHandTcp);
  ASSERT_EQ(urdf.dof(), 7);
  EXPECT_EQ(urdf.joint_names(), panda.joint_names());
  EXPECT_EQ(urdf.limits().q_min, panda.limits().q_min);
  EXPECT_EQ(urdf.limits().q_max, panda.limits().q_max);
  EXPECT_EQ(urdf.limits().qd_max, panda.limits().qd_max);
  ArmWorkspace a = urdf.MakeWorkspace(), b = panda.MakeWorkspace();
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = RandomJoints(panda, rng, 0.0);
    EXPECT_LT((urdf.ToolPose(q, a).matrix() - panda.ToolPose(q, b).matrix()).norm(), 1e-9);
  }
  // The only leaf is the default tip, the root the default base.
  EXPECT_EQ(Arm::FromUrdfFile(kPandaUrdf, "", "").dof(), 7);
}

TEST(RobotArm, JacobianMatchesFiniteDifferences) {
  for (const Arm& arm : {Arm::Panda(), Arm::FromUrdfString(SixJointUrdf(), "l0", "tool")}) {
    ArmWorkspace ws = arm.MakeWorkspace();
    std::mt19937 rng(11);
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::VectorXd q = RandomJoints(arm, rng);
      Eigen::Matrix<double, 6, Eigen::Dynamic> J;
      const Eigen::Isometry3d X = arm.ToolPoseAndJacobian(q, ws, &J);
      const double h = 1e-6;
      for (int i = 0; i < arm.dof(); ++i) {
        Eigen::VectorXd qp = q, qm = q;
        qp[i] += h;
        qm[i] -= h;
        const Eigen::Isometry3d Xp = arm.ToolPose(qp, ws), Xm = arm.ToolPose(qm, ws);
        const Eigen::Vector3d dp = (Xp.translation() - Xm.translation()) / (2 * h);
        const Eigen::AngleAxisd dR(Xp.linear() * Xm.linear().transpose());
        const Eigen::Vector3d w = dR.angle() * dR.axis() / (2 * h);
        EXPECT_LT((dp - J.col(i).head<3>()).norm(), 1e-6) << arm.name() << " joint " << i;
        EXPECT_LT((w - J.col(i).tail<3>()).norm(), 1e-6) << arm.name() << " joint " << i;
      }
      (void)X;
    }
  }
}

TEST(RobotArm, UrdfWithoutLimitsOrLinksIsRefusedNamingIt) {
  try {
    Arm::FromUrdfString(SixJointUrdf(""), "l0", "tool");
    FAIL() << "a revolute joint without <limit> was accepted";
  } catch (const InputError& e) {
    // urdfdom's own words, kept in the message.
    EXPECT_NE(std::string(e.what()).find("Joint [j3] is of type REVOLUTE but it does not specify "
                                         "limits"),
              std::string::npos)
        << e.what();
  }
  // A continuous joint may omit <limit> in URDF, but then it has no velocity limit.
  std::string continuous = SixJointUrdf("");
  continuous.replace(continuous.find("name=\"j3\" type=\"revolute\""),
                     std::string("name=\"j3\" type=\"revolute\"").size(),
                     "name=\"j3\" type=\"continuous\"");
  try {
    Arm::FromUrdfString(continuous, "l0", "tool");
    FAIL() << "a continuous joint without <limit> was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("joint 'j3' has no <limit>"), std::string::npos) << e.what();
  }
  try {
    Arm::FromUrdfString(SixJointUrdf(), "l0", "gripper");
    FAIL() << "a missing link was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no link named 'gripper'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Arm::FromUrdfString("<robot", "a", "b"), InputError);
  EXPECT_THROW(Arm::FromUrdfFile("/nonexistent.urdf", "a", "b"), InputError);
  const Arm six = Arm::FromUrdfString(SixJointUrdf(), "l0", "tool");
  EXPECT_EQ(six.dof(), 6);
  EXPECT_DOUBLE_EQ(six.limits().qd_max[2], 2.0);
  EXPECT_DOUBLE_EQ(six.limits().qdd_max[0], Arm::kDefaultUrdfAccelerationLimit);
}

// One control step: the damped least-squares velocity (before the limits) moves the tool point at
// the field's velocity and turns the tool axis at the commanded rate, by finite differences of
// the forward kinematics.
TEST(RobotExecute, ControlStepMatchesFiniteDifferences) {
  const Policy policy(TableCircle());
  const Arm arm = Arm::Panda();
  ExecutionOptions options;
  options.duration_s = 1.0;
  ExecutionController controller(policy, arm, options);
  ArmWorkspace ws = arm.MakeWorkspace();
  std::mt19937 rng(5);
  int checked = 0;
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q = Arm::PandaReadyPose();
    for (int i = 0; i < 7; ++i) q[i] += std::uniform_real_distribution<double>(-0.3, 0.3)(rng);
    q = q.cwiseMax(arm.limits().q_min).cwiseMin(arm.limits().q_max);
    ExecutionController::StepInfo info;
    Eigen::VectorXd qd_ik;
    controller.Compute(q, Eigen::VectorXd::Zero(7), &info, &qd_ik);
    if (info.manipulability < options.manipulability_threshold) continue;  // damped: not exact
    const double h = 1e-6;
    const Eigen::Isometry3d Xp = arm.ToolPose(q + h * qd_ik, ws), Xm = arm.ToolPose(q - h * qd_ik, ws);
    const Eigen::Vector3d v = (Xp.translation() - Xm.translation()) / (2 * h);
    EXPECT_LT((v - info.v_W).norm(), 1e-6 * std::max(1.0, info.v_W.norm())) << "trial " << trial;
    // The tool axis turns toward the inward normal at k_R times the angle.
    const Eigen::Vector3d z = info.X_WT.linear().col(2);
    const Eigen::Vector3d dz = (Xp.linear().col(2) - Xm.linear().col(2)) / (2 * h);
    const Eigen::Vector3d n = controller.inward_normal_W();
    const Eigen::Vector3d axis = z.cross(n).normalized();
    const Eigen::Vector3d expected_dz =
        (options.orientation_gain * info.orientation_error_rad * axis).cross(z);
    EXPECT_LT((dz - expected_dz).norm(), 1e-6) << "trial " << trial;
    ++checked;
  }
  EXPECT_GE(checked, 8);
}

// 10 random starts near the ready pose, each run 4 s at 500 Hz: no position, velocity or
// acceleration limit is ever exceeded (the run itself records every commanded velocity).
TEST(RobotExecute, LimitsAreNeverExceeded) {
  const Policy policy(TableCircle());
  const Arm arm = Arm::Panda();
  const JointLimits& lim = arm.limits();
  std::mt19937 rng(1);
  int scaled = 0;
  for (int trial = 0; trial < 10; ++trial) {
    ExecutionOptions options;
    options.duration_s = 4.0;
    options.speed_m_per_s = 0.5;  // fast, so the limits bind
    Eigen::VectorXd q = Arm::PandaReadyPose();
    for (int i = 0; i < 7; ++i) q[i] += std::uniform_real_distribution<double>(-0.5, 0.5)(rng);
    options.start_joints = q.cwiseMax(lim.q_min).cwiseMin(lim.q_max);
    const ExecutionResult r = Execute(policy, arm, options);
    const double dt = r.report.dt_s;
    for (Eigen::Index k = 0; k < r.time_s.size(); ++k) {
      for (int i = 0; i < 7; ++i) {
        ASSERT_GE(r.positions(i, k), lim.q_min[i]) << "trial " << trial << " step " << k;
        ASSERT_LE(r.positions(i, k), lim.q_max[i]) << "trial " << trial << " step " << k;
        ASSERT_LE(std::abs(r.velocities(i, k)), lim.qd_max[i] * (1 + 1e-12));
        const double previous = k > 0 ? r.velocities(i, k - 1) : 0.0;
        ASSERT_LE(std::abs(r.velocities(i, k) - previous), lim.qdd_max[i] * dt * (1 + 1e-9))
            << "trial " << trial << " step " << k << " joint " << i;
        // The positions are the integral of the commanded velocities.
        if (k > 0) {
          ASSERT_NEAR(r.positions(i, k), r.positions(i, k - 1) + dt * previous, 1e-12);
        }
      }
    }
    EXPECT_GE(r.report.min_velocity_margin, 0.0);
    EXPECT_GE(r.report.min_acceleration_margin, 0.0);
    if (r.report.scaled_steps > 0) ++scaled;
  }
  EXPECT_GE(scaled, 5) << "the limits should bind in most of these runs";
}

// A 0.4 m circle on a table: after convergence the tool path stays within 1 mm of the learned
// cycle for a whole period, and the tool axis within 1 degree of the inward normal.
TEST(RobotExecute, ConvergedToolPathTracksTheCycleWithinOneMillimetre) {
  const Model model = TableCircle(0.2);
  const Policy policy(model);
  const Arm arm = Arm::Panda();
  ExecutionOptions options;
  options.duration_s = 16.0;
  options.sketch = policy.LimitCycle(400);  // the circle itself
  const ExecutionResult r = Execute(policy, arm, options);
  const ExecutionReport& report = r.report;
  ASSERT_EQ(report.status, ExecutionReport::Status::kCompleted);
  EXPECT_GT(report.time_to_contact_s, 0.0);
  EXPECT_LT(report.time_to_contact_s, 8.0);
  ASSERT_GE(report.last_period_max_distance_to_cycle_m, 0.0);
  EXPECT_LT(report.last_period_max_distance_to_cycle_m, 1e-3) << report.BriefReport();
  EXPECT_LT(report.last_period_hausdorff_to_cycle_m, 1e-3) << report.BriefReport();
  EXPECT_LT(report.max_orientation_error_deg, 1.0) << report.BriefReport();
  EXPECT_GE(report.hausdorff_to_sketch_m, 0.0);
  EXPECT_GT(report.min_position_margin, 0.0);
  // The speed along the cycle is the field's: R * angular speed = 0.2 m/s.
  EXPECT_NEAR(report.mean_cycle_speed_m_per_s, 0.2, 1e-4);
  std::cout << report.BriefReport() << "\n";
}

// --speed: a positive time rescaling; the measured tool speed on the cycle is the one asked for,
// and the path is the same cycle.
TEST(RobotExecute, SpeedRescalesTimeNotTheCycle) {
  const Policy policy(TableCircle(0.2));
  const Arm arm = Arm::Panda();
  ExecutionOptions options;
  options.duration_s = 12.0;
  options.speed_m_per_s = 0.3;
  const ExecutionResult r = Execute(policy, arm, options);
  EXPECT_NEAR(r.report.speed_scale, 1.5, 1e-3);
  EXPECT_NEAR(r.report.period_s, 2 * M_PI / 1.5, 1e-2);
  ASSERT_GE(r.report.last_period_max_distance_to_cycle_m, 0.0);
  EXPECT_LT(r.report.last_period_max_distance_to_cycle_m, 1e-3) << r.report.BriefReport();
  // The tool's speed over the last second.
  const Eigen::Index last = r.time_s.size() - 1, first = last - 500;
  double length = 0.0;
  for (Eigen::Index k = first; k < last; ++k) length += (r.tool_path_W.col(k + 1) - r.tool_path_W.col(k)).norm();
  EXPECT_NEAR(length / (r.time_s[last] - r.time_s[first]), 0.3, 0.01);
}

// --speed's field s f is the policy of the same network over the base system with every rate
// (mu, alpha, angular speed) times s: its Floquet certificate holds with the same multipliers.
TEST(RobotExecute, SpeedKeepsTheFloquetMultipliers) {
  Model model = TableCircle(0.2);
  model.base.mu = 0.7;  // distinct rates, so a wrong scaling would show
  model.base.alpha = 1.3;
  const Policy policy(model);
  const Arm arm = Arm::Panda();
  ExecutionOptions options;
  options.duration_s = 1.0;
  options.speed_m_per_s = 0.45;
  ExecutionController controller(policy, arm, options);
  const double s = controller.speed_scale();
  Model scaled = model;
  scaled.base.mu *= s;
  scaled.base.alpha *= s;
  scaled.base.angular_speed *= s;
  const Policy scaled_policy(scaled);
  PolicyWorkspace ws = policy.MakeWorkspace(), scaled_ws = scaled_policy.MakeWorkspace();
  ExecutionController::StepInfo info;
  controller.Compute(Arm::PandaReadyPose(), Eigen::VectorXd::Zero(7), &info);
  const Eigen::Vector3d p = info.X_WT.translation();
  EXPECT_LT((info.v_W - scaled_policy.VelocityWorld(p, scaled_ws)).norm(), 1e-12 * info.v_W.norm());
  EXPECT_LT((info.v_W - s * policy.VelocityWorld(p, ws)).norm(), 1e-12 * info.v_W.norm());
  const FloquetReport original = ComputeFloquet(policy), executed = ComputeFloquet(scaled_policy);
  ASSERT_TRUE(original.consistent) << original.ToText();
  ASSERT_TRUE(executed.consistent) << executed.ToText();
  EXPECT_NEAR(executed.period, original.period / s, 1e-9);
  EXPECT_LT((executed.numerical - original.numerical).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((executed.numerical_exponents - s * original.numerical_exponents).cwiseAbs().maxCoeff(),
            1e-4);
}

// A push off the cycle and off the surface mid-run: the tool comes back within 1 mm.
TEST(RobotExecute, RecoversFromAPush) {
  const Policy policy(TableCircle(0.2));
  const Arm arm = Arm::Panda();
  ExecutionOptions options;
  options.duration_s = 22.0;
  options.push = true;
  options.push_time_s = 10.0;
  options.push_W = Eigen::Vector3d(0.04, 0.03, 0.03);
  const ExecutionResult r = Execute(policy, arm, options);
  const ExecutionReport& report = r.report;
  EXPECT_NEAR(report.push_displacement_m, options.push_W.norm(), 1e-4);
  const Eigen::Index k = static_cast<Eigen::Index>(std::llround(10.0 / report.dt_s));
  EXPECT_GT((r.tool_path_W.col(k) - r.tool_path_W.col(k - 1)).norm(), 0.05);  // the jump
  ASSERT_GT(report.time_back_on_cycle_s, 0.0) << report.BriefReport();
  EXPECT_LT(report.time_back_on_cycle_s, 8.0) << report.BriefReport();
  EXPECT_LT(report.last_period_max_distance_to_cycle_m, 1e-3) << report.BriefReport();
  std::cout << report.BriefReport() << "\n";
}

// Any serial chain: the 6-joint URDF arm (one redundant joint for the 5-D task) tracks a 0.2 m
// circle under it just as well.
TEST(RobotExecute, AUrdfArmTracksTheCycle) {
  const Arm arm = Arm::FromUrdfString(SixJointUrdf(), "l0", "tool");
  ExecutionOptions options;
  options.duration_s = 14.0;
  options.start_joints.resize(6);
  options.start_joints << 0.0, 0.5, 1.5, 0.0, M_PI - 2.0, 0.0;  // the tool pointing down
  const ExecutionResult r =
      Execute(Policy(TableCircle(0.1, Eigen::Vector3d(0.5, 0.0, 0.25))), arm, options);
  EXPECT_EQ(r.joint_names[5], "j6");
  ASSERT_GE(r.report.last_period_max_distance_to_cycle_m, 0.0) << r.report.BriefReport();
  EXPECT_LT(r.report.last_period_max_distance_to_cycle_m, 1e-3) << r.report.BriefReport();
  EXPECT_LT(r.report.max_orientation_error_deg, 1.0) << r.report.BriefReport();
  EXPECT_GE(r.report.min_velocity_margin, 0.0);
  EXPECT_GE(r.report.min_acceleration_margin, 0.0);
  std::cout << r.report.BriefReport() << "\n";
}

TEST(RobotExecute, UnreachableSketchOrStartIsRefusedSayingWhere) {
  const Arm arm = Arm::Panda();
  ExecutionOptions options;
  options.duration_s = 1.0;
  try {
    Execute(Policy(TableCircle(0.2, Eigen::Vector3d(1.5, 0.0, 0.3))), arm, options);
    FAIL() << "a cycle 1.3 to 1.7 m away was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("out of the arm's reach"), std::string::npos) << what;
    EXPECT_NE(what.find("its point 0 of 2048 at world (1.7"), std::string::npos) << what;
  }
  options.start_joints = Arm::PandaReadyPose();
  options.start_joints[3] = 0.0;
  try {
    Execute(Policy(TableCircle()), arm, options);
    FAIL() << "a start outside the limits was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("joint 'panda_joint4' = 0 is outside its limits"),
              std::string::npos)
        << e.what();
  }
  options.start_joints.resize(3);
  EXPECT_THROW(Execute(Policy(TableCircle()), arm, options), InputError);
}

// Inside the reach but not with the tool pointing down into the surface: the run stops with the
// joint or the singularity that blocks it, not a silent stall.
TEST(RobotExecute, ACycleTheArmCannotFollowIsRefusedWithTheCause) {
  const Arm arm = Arm::Panda();
  ExecutionOptions options;
  options.duration_s = 20.0;
  // A table 0.2 m under the base: the cycle is within the 1.2 m reach, but the tool cannot point
  // down at it 0.9 m out.
  try {
    Execute(Policy(TableCircle(0.2, Eigen::Vector3d(0.75, 0.0, -0.2))), arm, options);
    FAIL() << "the run did not refuse";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("the arm cannot follow the policy at tool point"), std::string::npos) << what;
    EXPECT_TRUE(what.find("is pinned at its") != std::string::npos ||
                what.find("singularity") != std::string::npos)
        << what;
    std::cout << what << "\n";
  }
  // The surface through the arm's own base (X_WS the identity): the elbow runs into its limit.
  try {
    Execute(Policy(Model::Identity(0.2)), arm, options);
    FAIL() << "the run did not refuse";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("joint 'panda_joint4' is pinned at its lower limit -3.0718"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("at t = "), std::string::npos) << what;
  }
}

TEST(RobotExecute, OptionsAndReportStartOutInvalid) {
  ExecutionOptions options;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("duration_s"), std::string::npos);
  options.duration_s = 1.0;
  EXPECT_TRUE(options.IsValid(&why)) << why;
  options.push = true;
  options.push_time_s = 2.0;
  EXPECT_FALSE(options.IsValid(&why));
  const ExecutionReport report;
  EXPECT_EQ(report.status, ExecutionReport::Status::kNotRun);
  EXPECT_EQ(report.BriefReport(), "Execute was not called");
  EXPECT_LT(report.steps, 0);
}

class ExecuteCli : public testing::CliTest {};

TEST_F(ExecuteCli, WritesJointTrajectoryJsonAndCsv) {
  const std::string model = Path("circle.json");
  SaveModel(TableCircle(), model);
  const testing::CliResult json =
      Run("execute '" + model + "' --robot panda --duration 2 --rate 250 --push 1,0,0,0.02 -o '" +
          Path("run.json") + "'");
  ASSERT_EQ(json.code, 0) << json.err;
  const nlohmann::json j = nlohmann::json::parse(testing::ReadFile(Path("run.json")));
  ASSERT_EQ(j["joint_names"].size(), 7u);
  EXPECT_EQ(j["joint_names"][0], "panda_joint1");
  ASSERT_EQ(j["points"].size(), 501u);
  EXPECT_EQ(j["points"][0]["positions"].size(), 7u);
  EXPECT_EQ(j["points"][0]["velocities"].size(), 7u);
  EXPECT_DOUBLE_EQ(j["points"][500]["time_from_start"].get<double>(), 2.0);
  EXPECT_EQ(j["tool_path"].size(), 501u);
  EXPECT_EQ(j["tool_path"][0].size(), 3u);
  EXPECT_EQ(j["report"]["status"], "completed");
  EXPECT_NEAR(j["report"]["push_displacement_m"].get<double>(), 0.02, 1e-4);

  const testing::CliResult csv = Run("execute '" + model + "' --robot '" + kPandaUrdf +
                                     "' --tip-link panda_hand_tcp --base 0.1,0,0 --duration 1 "
                                     "--speed 0.1 -o '" + Path("run.csv") + "'");
  ASSERT_EQ(csv.code, 0) << csv.err;
  const std::string text = testing::ReadFile(Path("run.csv"));
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "time,q1,q2,q3,q4,q5,q6,q7,qd1,qd2,qd3,qd4,qd5,qd6,qd7,x,y,z");

  const testing::CliResult far = Run("execute '" + model + "' --robot panda --base 3,0,0 "
                                     "--duration 1 -o '" + Path("far.json") + "'");
  EXPECT_EQ(far.code, 1);
  EXPECT_NE(far.err.find("out of the arm's reach"), std::string::npos) << far.err;
  const testing::CliResult bad = Run("execute '" + model + "' --robot panda --start-joints 0,0 "
                                     "--duration 1 -o '" + Path("bad.json") + "'");
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("expected 7 joint values"), std::string::npos) << bad.err;
  const testing::CliResult usage =
      Run("execute '" + model + "' --robot panda --push 1,2 --duration 1 -o x.json");
  EXPECT_EQ(usage.code, 2);
}

}  // namespace
}  // namespace sddt

namespace sddt {
namespace {

int CountColour(const Image& image, const Eigen::Vector3i& rgb, int tolerance = 40) {
  int count = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      if ((image.Rgb(x, y) - rgb).cwiseAbs().maxCoeff() <= tolerance) ++count;
    }
  }
  return count;
}

const Eigen::Vector3i kOrangeRgb(255, 140, 0);

// The robot figure: four panels; the tool path drawn in orange where the surface panel maps it.
TEST(RobotPlot, DrawsTheArmTheToolPathAndTheJoints) {
  const Model model = testing::TableCircle();
  const Policy policy(model);
  const Arm arm = Arm::Panda();
  ExecutionOptions options;
  options.duration_s = 10.0;
  const ExecutionResult r = Execute(policy, arm, options);
  RobotRun run;
  run.joint_names = r.joint_names;
  run.time_s = r.time_s;
  run.positions = r.positions;
  run.tool_path_W = r.tool_path_W;
  run.q_min = arm.limits().q_min;
  run.q_max = arm.limits().q_max;
  ArmWorkspace ws = arm.MakeWorkspace();
  for (Eigen::Index k : {Eigen::Index{0}, r.time_s.size() - 1}) {
    run.arm_W.push_back(arm.FrameOrigins(r.positions.col(k), ws));
    run.arm_times_s.push_back(r.time_s[k]);
  }
  // The last frame origin is the tool point.
  EXPECT_LT((run.arm_W.back().rightCols<1>() - r.tool_path_W.rightCols<1>()).norm(), 1e-12);
  PlotOptions plot_options;
  plot_options.width = 1000;
  plot_options.height = 900;
  const Plot plot = RenderRobotPlot(model, policy.LimitCycle(200), run, plot_options);
  ASSERT_EQ(plot.panels.size(), 4u);
  EXPECT_EQ(plot.image.width, 1000);
  EXPECT_GT(CountColour(plot.image, kOrangeRgb), 200);
  // The end of the tool path, on the surface panel (sketch coordinates a = x_S, b = z_S).
  const Eigen::Vector3d end_S = model.X_WS.inverse() * Eigen::Vector3d(r.tool_path_W.rightCols<1>());
  const Eigen::Vector2d px = plot.panels[2].ToPixel(Eigen::Vector3d(end_S.x(), 0.0, end_S.z()));
  int near = 0;
  for (int dy = -2; dy <= 2; ++dy) {
    for (int dx = -2; dx <= 2; ++dx) {
      const Eigen::Vector3i c = plot.image.Rgb(static_cast<int>(px.x()) + dx, static_cast<int>(px.y()) + dy);
      // Orange, or the red cycle it lies on.
      if ((c - kOrangeRgb).cwiseAbs().maxCoeff() <= 60 || (c.x() > 150 && c.y() < 100)) ++near;
    }
  }
  EXPECT_GT(near, 0);
  run.q_min.resize(3);
  EXPECT_THROW(RenderRobotPlot(model, Eigen::Matrix2Xd(2, 0), run, plot_options), InputError);
}

class RobotFigureCli : public testing::CliTest {};

// `sddt plot --kind robot` and the tool path in `sddt overlay`, on a circle on the wall of the
// bundled star scene (X_WS the scene's plane), the arm placed in front of the wall.
TEST_F(RobotFigureCli, PlotAndOverlayDrawTheRun) {
  const std::string scene = std::string(SDDT_SOURCE_DIR) + "/datasets/scenes/star-wall-oblique.json";
  Model model = Model::Identity(0.15);
  model.X_WS.translation() << 0.3, 2.0, 1.2;  // the scene's plane: T_world_plane
  SaveModel(model, Path("wall.json"));
  const std::string base = "--robot panda --base -0.2,1.7,1.2,-0.7071068,0,0,0.7071068";
  const testing::CliResult run = Run("execute '" + Path("wall.json") + "' " + base +
                                     " --duration 8 -o '" + Path("run.json") + "'");
  ASSERT_EQ(run.code, 0) << run.err;
  const testing::CliResult plot = Run("plot '" + Path("wall.json") + "' --kind robot --execution '" +
                                      Path("run.json") + "' " + base + " -o '" + Path("robot.png") + "'");
  ASSERT_EQ(plot.code, 0) << plot.err;
  const Image figure = ReadImage(Path("robot.png"));
  EXPECT_EQ(figure.width, 1200);
  EXPECT_GT(CountColour(figure, kOrangeRgb), 200);
  const testing::CliResult overlay = Run("overlay '" + Path("wall.json") + "' --scene '" + scene +
                                         "' --execution '" + Path("run.json") + "' -o '" +
                                         Path("overlay.png") + "'");
  ASSERT_EQ(overlay.code, 0) << overlay.err;
  EXPECT_GT(CountColour(ReadImage(Path("overlay.png")), kOrangeRgb), 100);
  // The wrong arm for the run is refused.
  const testing::CliResult wrong = Run("plot '" + Path("wall.json") + "' --kind robot --execution '" +
                                       Path("run.json") + "' -o '" + Path("x.png") + "'");
  EXPECT_EQ(wrong.code, 1);
  EXPECT_NE(wrong.err.find("--kind robot needs --execution RUN.json and --robot"), std::string::npos)
      << wrong.err;
}

}  // namespace
}  // namespace sddt
