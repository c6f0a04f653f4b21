// One control step of `sddt execute` (ExecutionController::Compute: forward kinematics and the
// Jacobian by KDL, the policy's velocity, the 5-D damped least squares with the null-space term,
// the limit scaling) on the Panda, for the identity policy of a 0.4 m circle and for a policy of
// the fit's default architecture; and the forward kinematics and Jacobian alone.
//   build/bench/robot_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "sddt/arm.hpp"
#include "sddt/execute.hpp"
#include "sddt/fit.hpp"
#include "sddt/model.hpp"
#include "sddt/policy.hpp"

namespace {

sddt::Model TableModel(int architecture) {
  sddt::Model model = sddt::Model::Identity(0.2);
  if (architecture == 1) {
    const sddt::InnArchitecture arch = sddt::FitOptions::DefaultArchitecture();
    model = sddt::Model::Identity(0.2, Eigen::Vector2d::Zero(), arch);
    sddt::CouplingInn inn(arch);
    inn.Initialise(1, 0.05);  // small weights: invertible in double precision on the cycle
    model.parameters = inn.parameters();
  }
  model.X_WS.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  model.X_WS.translation() << 0.5, 0.0, 0.3;
  return model;
}

// Steps along a short run so that the states are the ones a real run visits.
void BM_ControlStep(benchmark::State& state) {
  const sddt::Policy policy(TableModel(static_cast<int>(state.range(0))));
  const sddt::Arm arm = sddt::Arm::Panda();
  sddt::ExecutionOptions options;
  options.duration_s = 1.0;
  sddt::ExecutionController controller(policy, arm, options);
  Eigen::VectorXd q = sddt::Arm::PandaReadyPose(), qd = Eigen::VectorXd::Zero(7);
  const Eigen::VectorXd start = q;
  sddt::ExecutionController::StepInfo info;
  int k = 0;
  for (auto _ : state) {
    const Eigen::VectorXd& next = controller.Compute(q, qd, &info);
    qd = next;
    q += controller.dt() * qd;
    if (++k == 2000) {  // back to the start every 4 s of simulated time
      k = 0;
      q = start;
      qd.setZero();
    }
  }
  state.SetLabel((state.range(0) == 0 ? "identity INN, " : "") +
                 policy.model().architecture.Describe());
}
BENCHMARK(BM_ControlStep)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The policy's share of a step: its velocity at the tool point, in world.
void BM_PolicyVelocityWorld(benchmark::State& state) {
  const sddt::Policy policy(TableModel(static_cast<int>(state.range(0))));
  sddt::PolicyWorkspace ws = policy.MakeWorkspace();
  const Eigen::Vector3d p(0.45, 0.05, 0.32);
  for (auto _ : state) benchmark::DoNotOptimize(policy.VelocityWorld(p, ws).data());
  state.SetLabel(policy.model().architecture.Describe());
}
BENCHMARK(BM_PolicyVelocityWorld)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_PandaPoseAndJacobian(benchmark::State& state) {
  const sddt::Arm arm = sddt::Arm::Panda();
  sddt::ArmWorkspace ws = arm.MakeWorkspace();
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, 7);
  const Eigen::VectorXd q = sddt::Arm::PandaReadyPose();
  for (auto _ : state) benchmark::DoNotOptimize(arm.ToolPoseAndJacobian(q, ws, &J).matrix().data());
}
BENCHMARK(BM_PandaPoseAndJacobian)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
