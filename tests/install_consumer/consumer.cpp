// Builds a base-system model through the installed headers and library and queries the policy.
#include <cmath>
#include <iostream>

#include <sddt/model.hpp>
#include <sddt/policy.hpp>

int main() {
  const sddt::Model model = sddt::Model::Identity(2.0);
  const sddt::Policy policy(model);
  sddt::PolicyWorkspace ws = policy.MakeWorkspace();
  // On the base cycle of radius 2 the velocity is tangential with speed 2 (radius x 1 rad/s).
  const Eigen::Vector3d v = policy.Velocity(Eigen::Vector3d(2.0, 0.0, 0.0), ws);
  const bool ok = std::abs(v.x()) < 1e-12 && std::abs(v.y()) < 1e-12 && std::abs(v.z() - 2.0) < 1e-12;
  std::cout << "velocity " << v.transpose() << (ok ? " ok" : " WRONG") << "\n";
  return ok ? 0 : 1;
}
