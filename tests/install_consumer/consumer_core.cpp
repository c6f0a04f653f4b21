// A controller's view of sddt: only sddt::core. Queries the base-system policy and its Jacobian
// through the installed headers and library.
#include <cmath>
#include <iostream>

#include <sddt/floquet.hpp>
#include <sddt/model.hpp>
#include <sddt/policy.hpp>

int main() {
  const sddt::Policy policy(sddt::Model::Identity(2.0));
  sddt::PolicyWorkspace ws = policy.MakeWorkspace();
  if (!policy.IsCompatible(ws)) {
    std::cout << "workspace refused WRONG\n";
    return 1;
  }
  // On the base cycle of radius 2 (mu = alpha = 1, 1 rad/s): v = (0, 0, 2), and the Jacobian is
  // -2 mu x x^T / R^2 = -2 along x, the rotation in (x, z) and -alpha along y.
  Eigen::Matrix3d J;
  const Eigen::Vector3d v = policy.Velocity(Eigen::Vector3d(2.0, 0.0, 0.0), ws, &J);
  Eigen::Matrix3d expected;
  expected << -2.0, 0.0, -1.0, 0.0, -1.0, 0.0, 1.0, 0.0, 0.0;
  const bool ok = (v - Eigen::Vector3d(0.0, 0.0, 2.0)).norm() < 1e-12 &&
                  (J - expected).norm() < 1e-12 &&
                  sddt::ComputeFloquet(policy, 1e-6).consistent;
  std::cout << "core-only velocity " << v.transpose() << ", Jacobian and Floquet certificate"
            << (ok ? " ok" : " WRONG") << "\n";
  return ok ? 0 : 1;
}
