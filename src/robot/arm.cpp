// Kinematic arms on KDL: the Panda from its modified-DH parameters, URDF chains through
// kdl_parser, joint limits from urdfdom's model.
#include "sddt/arm.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <console_bridge/console.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <urdf_parser/urdf_parser.h>

#include "sddt/error.hpp"

namespace sddt {

struct Arm::Impl {
  std::string name;
  KDL::Chain chain;
  std::vector<std::string> joint_names;
  JointLimits limits;
  Eigen::VectorXd default_joints;
  double reach = 0.0;
};

struct ArmWorkspace::Impl {
  explicit Impl(const KDL::Chain& chain)
      : fk(chain), jac(chain), q(chain.getNrOfJoints()), J(chain.getNrOfJoints()) {}
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainJntToJacSolver jac;
  KDL::JntArray q;
  KDL::Jacobian J;
  KDL::Frame frame;
};

ArmWorkspace::ArmWorkspace() = default;
ArmWorkspace::~ArmWorkspace() = default;
ArmWorkspace::ArmWorkspace(ArmWorkspace&&) noexcept = default;
ArmWorkspace& ArmWorkspace::operator=(ArmWorkspace&&) noexcept = default;

namespace {

double ChainReach(const KDL::Chain& chain) {
  double reach = 0.0;
  for (unsigned int i = 0; i < chain.getNrOfSegments(); ++i) {
    reach += chain.getSegment(i).getFrameToTip().p.Norm();
  }
  return reach;
}

Eigen::Isometry3d ToEigen(const KDL::Frame& f) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = f.M(r, c);
    X.translation()[r] = f.p[r];
  }
  return X;
}

// Franka Emika Panda, "Robot and interface specifications", Denavit-Hartenberg parameters
// (modified, Craig's convention: T_i = RotX(alpha_i) TransX(a_i) RotZ(q_i) TransZ(d_i)) and the
// joint space limits (https://frankaemika.github.io/docs/control_parameters.html).
struct DhRow {
  double a, d, alpha;
};
constexpr double kPi = 3.14159265358979323846;
constexpr DhRow kPandaDh[7] = {{0.0, 0.333, 0.0},         {0.0, 0.0, -kPi / 2},
                               {0.0, 0.316, kPi / 2},     {0.0825, 0.0, kPi / 2},
                               {-0.0825, 0.384, -kPi / 2}, {0.0, 0.0, kPi / 2},
                               {0.088, 0.0, kPi / 2}};
constexpr double kPandaFlangeD = 0.107;
constexpr double kPandaHandTcpZ = 0.1034;  // libfranka's default F_T_EE (Franka Hand)
constexpr double kPandaQMin[7] = {-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973};
constexpr double kPandaQMax[7] = {2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973};
constexpr double kPandaQdMax[7] = {2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100};
constexpr double kPandaQddMax[7] = {15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0};

// Fixed part of row i of the DH table, the frame before joint i rotates.
KDL::Frame DhPre(const DhRow& row) {
  return KDL::Frame(KDL::Rotation::RotX(row.alpha), KDL::Vector(row.a, 0.0, 0.0));
}

Eigen::VectorXd FromArray(const double (&values)[7]) {
  return Eigen::Map<const Eigen::VectorXd>(values, 7);
}

// urdfdom reports why a description does not parse through console_bridge, on stderr; while a
// URDF is read, its errors are collected instead, for the message of the error we throw.
class CapturedConsole : public console_bridge::OutputHandler {
 public:
  CapturedConsole() : level_(console_bridge::getLogLevel()) {
    console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_ERROR);
    console_bridge::useOutputHandler(this);
  }
  ~CapturedConsole() override {
    console_bridge::restorePreviousOutputHandler();
    console_bridge::setLogLevel(level_);
  }
  CapturedConsole(const CapturedConsole&) = delete;
  CapturedConsole& operator=(const CapturedConsole&) = delete;
  void log(const std::string& text, console_bridge::LogLevel, const char*, int) override {
    if (!text_.empty()) text_ += "; ";
    text_ += text;
  }
  // ": what urdfdom said", or "".
  std::string Said() const { return text_.empty() ? "" : " (" + text_ + ")"; }

 private:
  console_bridge::LogLevel level_;
  std::string text_;
};

}  // namespace

Arm::Arm(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}

Arm Arm::Panda(PandaTool tool) {
  auto impl = std::make_shared<Impl>();
  impl->name = tool == PandaTool::kFlange ? "panda (flange)" : "panda (hand TCP)";
  // Segment i: joint i about z, then TransZ(d_i) and the fixed part of row i + 1.
  for (int i = 0; i < 7; ++i) {
    KDL::Frame tip = KDL::Frame(KDL::Vector(0.0, 0.0, kPandaDh[i].d));
    if (i + 1 < 7) {
      tip = tip * DhPre(kPandaDh[i + 1]);
    } else {
      tip = tip * KDL::Frame(KDL::Vector(0.0, 0.0, kPandaFlangeD));
      if (tool == PandaTool::kHandTcp) {
        tip = tip * KDL::Frame(KDL::Rotation::RotZ(-kPi / 4), KDL::Vector(0.0, 0.0, kPandaHandTcpZ));
      }
    }
    const std::string joint = "panda_joint" + std::to_string(i + 1);
    impl->chain.addSegment(
        KDL::Segment("panda_link" + std::to_string(i + 1), KDL::Joint(joint, KDL::Joint::RotZ), tip));
    impl->joint_names.push_back(joint);
  }
  // Row 1's fixed part is the identity (a_1 = alpha_1 = 0), so the chain starts at joint 1.
  impl->limits.q_min = FromArray(kPandaQMin);
  impl->limits.q_max = FromArray(kPandaQMax);
  impl->limits.qd_max = FromArray(kPandaQdMax);
  impl->limits.qdd_max = FromArray(kPandaQddMax);
  impl->default_joints = PandaReadyPose();
  impl->reach = ChainReach(impl->chain);
  return Arm(std::move(impl));
}

Eigen::VectorXd Arm::PandaReadyPose() {
  Eigen::VectorXd q(7);
  q << 0.0, -kPi / 4, 0.0, -3 * kPi / 4, 0.0, kPi / 2, kPi / 4;
  return q;
}

Arm Arm::FromUrdfFile(const std::string& path, const std::string& base_link,
                      const std::string& tip_link, double acceleration_limit) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read the URDF file '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  if (text.str().size() > (std::size_t{64} << 20)) {
    throw InputError("the URDF file '" + path + "' is larger than 64 MiB");
  }
  return FromUrdfString(text.str(), base_link, tip_link, acceleration_limit, "URDF '" + path + "'");
}

Arm Arm::FromUrdfString(const std::string& xml, const std::string& base_link,
                        const std::string& tip_link, double acceleration_limit,
                        const std::string& source_name) {
  if (!(acceleration_limit > 0.0) || !std::isfinite(acceleration_limit)) {
    throw InputError(source_name + ": the acceleration limit must be a positive number");
  }
  CapturedConsole console;
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  if (!model) {
    throw InputError(source_name + ": not a valid URDF robot description" + console.Said());
  }
  std::string base = base_link, tip = tip_link;
  if (base.empty() && model->getRoot()) base = model->getRoot()->name;
  if (tip.empty()) {
    std::vector<std::string> leaves;
    for (const auto& entry : model->links_) {
      if (entry.second->child_links.empty()) leaves.push_back(entry.first);
    }
    if (leaves.size() != 1) {
      std::string names;
      for (const std::string& leaf : leaves) names += (names.empty() ? "'" : ", '") + leaf + "'";
      throw InputError(source_name + ": name the tip link: the robot has " +
                       std::to_string(leaves.size()) + " leaf links (" + names + ")");
    }
    tip = leaves[0];
  }
  for (const std::string& link : {base, tip}) {
    if (!model->getLink(link)) {
      throw InputError(source_name + ": no link named '" + link + "' (robot '" + model->getName() +
                       "')");
    }
  }
  KDL::Tree tree;
  if (!kdl_parser::treeFromUrdfModel(*model, tree)) {
    throw InputError(source_name + ": kdl_parser could not build a kinematic tree from it" +
                     console.Said());
  }
  auto impl = std::make_shared<Impl>();
  impl->name = model->getName() + " (" + base + " to " + tip + ")";
  if (!tree.getChain(base, tip, impl->chain)) {
    throw InputError(source_name + ": no serial chain from link '" + base + "' to link '" + tip +
                     "'");
  }
  const int n = static_cast<int>(impl->chain.getNrOfJoints());
  if (n == 0) {
    throw InputError(source_name + ": the chain from '" + base + "' to '" + tip +
                     "' has no moving joint");
  }
  impl->limits.q_min.resize(n);
  impl->limits.q_max.resize(n);
  impl->limits.qd_max.resize(n);
  impl->limits.qdd_max = Eigen::VectorXd::Constant(n, acceleration_limit);
  int j = 0;
  for (unsigned int s = 0; s < impl->chain.getNrOfSegments(); ++s) {
    const KDL::Joint& kdl_joint = impl->chain.getSegment(s).getJoint();
    if (kdl_joint.getType() == KDL::Joint::Fixed) continue;
    const std::string& name = kdl_joint.getName();
    const urdf::JointConstSharedPtr joint = model->getJoint(name);
    if (!joint) throw InputError(source_name + ": joint '" + name + "' is not in the model");
    if (joint->type == urdf::Joint::FLOATING || joint->type == urdf::Joint::PLANAR) {
      throw InputError(source_name + ": joint '" + name +
                       "' is floating or planar; only revolute, continuous and prismatic joints "
                       "make a serial arm");
    }
    const std::string where = source_name + ": joint '" + name + "'";
    if (!joint->limits) {
      throw InputError(where + " has no <limit>: a robot needs its position and velocity limits");
    }
    double lower = joint->limits->lower, upper = joint->limits->upper;
    if (joint->type == urdf::Joint::CONTINUOUS) {
      lower = -2 * kPi;
      upper = 2 * kPi;
    } else if (!(lower < upper) || !std::isfinite(lower) || !std::isfinite(upper)) {
      throw InputError(where + ": expected <limit lower < upper>, found lower " +
                       ShortestNumber(lower) + ", upper " + ShortestNumber(upper));
    }
    if (!(joint->limits->velocity > 0.0) || !std::isfinite(joint->limits->velocity)) {
      throw InputError(where + ": expected a positive <limit velocity>, found " +
                       ShortestNumber(joint->limits->velocity));
    }
    impl->limits.q_min[j] = lower;
    impl->limits.q_max[j] = upper;
    impl->limits.qd_max[j] = joint->limits->velocity;
    impl->joint_names.push_back(name);
    ++j;
  }
  impl->default_joints = (impl->limits.q_min + impl->limits.q_max) / 2;
  impl->reach = ChainReach(impl->chain);
  return Arm(std::move(impl));
}

const std::string& Arm::name() const { return impl_->name; }
int Arm::dof() const { return static_cast<int>(impl_->joint_names.size()); }
const std::vector<std::string>& Arm::joint_names() const { return impl_->joint_names; }
const JointLimits& Arm::limits() const { return impl_->limits; }
const Eigen::VectorXd& Arm::default_joints() const { return impl_->default_joints; }
double Arm::reach() const { return impl_->reach; }
const Eigen::Isometry3d& Arm::X_WB() const { return X_WB_; }

void Arm::set_X_WB(const Eigen::Isometry3d& X_WB) {
  const Eigen::Matrix3d R = X_WB.linear();
  if (!X_WB.matrix().allFinite() ||
      !(R.transpose() * R).isApprox(Eigen::Matrix3d::Identity(), 1e-9) || R.determinant() < 0) {
    throw InputError("the arm's base pose X_WB must be a finite rigid transform");
  }
  X_WB_ = X_WB;
}

ArmWorkspace Arm::MakeWorkspace() const {
  ArmWorkspace ws;
  ws.impl_ = std::make_unique<ArmWorkspace::Impl>(impl_->chain);
  return ws;
}

Eigen::Isometry3d Arm::ToolPose(const Eigen::Ref<const Eigen::VectorXd>& q, ArmWorkspace& ws) const {
  ArmWorkspace::Impl& w = *ws.impl();
  w.q.data = q;
  w.fk.JntToCart(w.q, w.frame);
  return X_WB_ * ToEigen(w.frame);
}

Eigen::Isometry3d Arm::ToolPoseAndJacobian(const Eigen::Ref<const Eigen::VectorXd>& q,
                                           ArmWorkspace& ws,
                                           Eigen::Matrix<double, 6, Eigen::Dynamic>* J) const {
  ArmWorkspace::Impl& w = *ws.impl();
  w.q.data = q;
  w.fk.JntToCart(w.q, w.frame);
  // KDL: the Jacobian of the tip's velocity (reference point at the tip), in base coordinates.
  w.jac.JntToJac(w.q, w.J);
  const Eigen::Matrix3d R_WB = X_WB_.linear();
  J->resize(6, dof());
  J->topRows<3>().noalias() = R_WB * w.J.data.topRows<3>();
  J->bottomRows<3>().noalias() = R_WB * w.J.data.bottomRows<3>();
  return X_WB_ * ToEigen(w.frame);
}

Eigen::Matrix3Xd Arm::FrameOrigins(const Eigen::Ref<const Eigen::VectorXd>& q,
                                   ArmWorkspace& ws) const {
  ArmWorkspace::Impl& w = *ws.impl();
  w.q.data = q;
  const int segments = static_cast<int>(impl_->chain.getNrOfSegments());
  Eigen::Matrix3Xd origins(3, segments + 1);
  origins.col(0) = X_WB_.translation();
  for (int s = 1; s <= segments; ++s) {
    w.fk.JntToCart(w.q, w.frame, s);
    origins.col(s) = X_WB_ * Eigen::Vector3d(w.frame.p.x(), w.frame.p.y(), w.frame.p.z());
  }
  return origins;
}

void Arm::CheckJoints(const Eigen::Ref<const Eigen::VectorXd>& q, const std::string& what) const {
  if (q.size() != dof()) {
    throw InputError(what + ": expected " + std::to_string(dof()) + " joint values for " + name() +
                     ", found " + std::to_string(q.size()));
  }
  const JointLimits& lim = limits();
  for (int i = 0; i < dof(); ++i) {
    const std::string& joint = joint_names()[static_cast<std::size_t>(i)];
    if (!std::isfinite(q[i])) throw InputError(what + ": joint '" + joint + "' is not finite");
    if (q[i] < lim.q_min[i] || q[i] > lim.q_max[i]) {
      throw InputError(what + ": joint '" + joint + "' = " + ShortestNumber(q[i]) +
                       " is outside its limits [" + ShortestNumber(lim.q_min[i]) + ", " +
                       ShortestNumber(lim.q_max[i]) + "]");
    }
  }
}

}  // namespace sddt
