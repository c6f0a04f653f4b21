#pragma once
// Kinematic serial arms: the Franka Emika Panda from its published modified-DH parameters and
// limits, or any serial chain of a URDF file between a base link and a tip link. Built on KDL
// (orocos-kdl, kdl_parser) and urdfdom, which stay inside src/robot/: this header speaks Eigen.
//
// Frames: W world, B the arm's base (X_WB, set with set_X_WB), T the tool frame at the tip of the
// chain (the Panda's flange, or its hand TCP). The tool axis is T's z axis.
//
// Like Policy and PolicyWorkspace: an Arm is immutable once built (apart from set_X_WB) and may be
// shared between threads; each thread queries it through its own ArmWorkspace (the KDL solvers'
// scratch), made once with MakeWorkspace().
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sddt {

// Per-joint limits, radians (rad/s, rad/s^2) for revolute joints, metres for prismatic ones.
struct JointLimits {
  Eigen::VectorXd q_min, q_max;  // position
  Eigen::VectorXd qd_max;        // |velocity| (> 0)
  Eigen::VectorXd qdd_max;       // |acceleration| (> 0)
};

// Scratch buffers of the kinematics of one arm; opaque (KDL inside).
class ArmWorkspace {
 public:
  ArmWorkspace();
  ~ArmWorkspace();
  ArmWorkspace(ArmWorkspace&&) noexcept;
  ArmWorkspace& operator=(ArmWorkspace&&) noexcept;
  struct Impl;
  Impl* impl() const { return impl_.get(); }

 private:
  std::unique_ptr<Impl> impl_;
  friend class Arm;
};

class Arm {
 public:
  // Which tool frame the Panda ends in.
  enum class PandaTool {
    kFlange,  // the flange (link 8): d = 0.107 m past joint 7's frame
    // Franka Hand's TCP, libfranka's default F_T_EE: 0.1034 m along the flange's z axis, rotated
    // -45 degrees about it.
    kHandTcp,
  };
  // The Franka Emika Panda (7 revolute joints). Modified (Craig) DH parameters, joint position,
  // velocity and acceleration limits from Franka's "Robot and interface specifications"
  // (https://frankaemika.github.io/docs/control_parameters.html); the numbers are in arm.cpp and
  // datasets/robots/panda.urdf holds the same chain and position and velocity limits.
  static Arm Panda(PandaTool tool = PandaTool::kHandTcp);
  // The ready pose of Franka's examples, (0, -pi/4, 0, -3pi/4, 0, pi/2, pi/4): the flange points
  // straight down.
  static Eigen::VectorXd PandaReadyPose();

  // The serial chain from `base_link` to `tip_link` of a URDF file (or text): fixed joints are
  // folded into the links, revolute, continuous and prismatic joints are the arm's joints. Their
  // position and velocity limits come from the URDF's <limit>; a revolute or prismatic joint
  // without one (or with lower >= upper, or velocity <= 0) is refused with sddt::InputError naming
  // the joint, as is a missing link or a file that does not parse. A continuous joint gets
  // +-2 pi. URDF has no acceleration limits: every joint gets `acceleration_limit`. An empty
  // base_link is the URDF's root, an empty tip_link its only leaf link (refused when several).
  static constexpr double kDefaultUrdfAccelerationLimit = 10.0;
  static Arm FromUrdfFile(const std::string& path, const std::string& base_link,
                          const std::string& tip_link,
                          double acceleration_limit = kDefaultUrdfAccelerationLimit);
  static Arm FromUrdfString(const std::string& xml, const std::string& base_link,
                            const std::string& tip_link,
                            double acceleration_limit = kDefaultUrdfAccelerationLimit,
                            const std::string& source_name = "URDF");

  const std::string& name() const;
  int dof() const;
  const std::vector<std::string>& joint_names() const;
  const JointLimits& limits() const;
  // A start inside the limits: the Panda's ready pose, else the middle of every joint's range.
  const Eigen::VectorXd& default_joints() const;
  // The sum of the lengths of the chain's link translations (base to tool): no point farther
  // than this from the base origin can be reached.
  double reach() const;

  const Eigen::Isometry3d& X_WB() const;
  void set_X_WB(const Eigen::Isometry3d& X_WB);

  ArmWorkspace MakeWorkspace() const;

  // Pose of the tool frame in world, X_WT(q). q has dof() entries. Allocates nothing.
  Eigen::Isometry3d ToolPose(const Eigen::Ref<const Eigen::VectorXd>& q, ArmWorkspace& ws) const;
  // The geometric Jacobian of the tool frame in world coordinates, rows (v; omega) with v the
  // velocity of the tool point: J is 6 x dof(). Returns X_WT too. Allocates nothing once J has
  // its size.
  Eigen::Isometry3d ToolPoseAndJacobian(const Eigen::Ref<const Eigen::VectorXd>& q,
                                        ArmWorkspace& ws, Eigen::Matrix<double, 6, Eigen::Dynamic>* J) const;

  // The origins of the chain's frames in world, base to tool: the base, then the tip of every
  // segment (so the arm can be drawn as a polyline). 3 x (segments + 1).
  Eigen::Matrix3Xd FrameOrigins(const Eigen::Ref<const Eigen::VectorXd>& q, ArmWorkspace& ws) const;

  // Throws sddt::InputError naming the joint (and `what`) when q has the wrong size, is not
  // finite or lies outside the position limits.
  void CheckJoints(const Eigen::Ref<const Eigen::VectorXd>& q, const std::string& what) const;

  struct Impl;

 private:
  explicit Arm(std::shared_ptr<const Impl> impl);
  std::shared_ptr<const Impl> impl_;
  Eigen::Isometry3d X_WB_ = Eigen::Isometry3d::Identity();
};

}  // namespace sddt
