#pragma once
// What the robot commands share: the arm options (--robot, --tool, --base, --base-link,
// --tip-link, --acceleration-limit) and reading the JSON file `sddt execute` writes.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sddt/arm.hpp"

namespace CLI {
class App;
class Validator;
}  // namespace CLI

namespace sddt::cli {

// "a,b,c" -> finite numbers, as many as one of `counts` allows (empty: any positive count); ""
// or the reason why not.
std::string ParseNumberList(const std::string& text, const std::vector<std::size_t>& counts,
                            const std::string& expected, std::vector<double>* values);
CLI::Validator NumberListValidator(std::vector<std::size_t> counts, std::string expected);

struct ArmArguments {
  std::string robot;  // "panda" or a URDF file
  std::string tool = "hand";
  std::string base_link, tip_link;
  double acceleration_limit = Arm::kDefaultUrdfAccelerationLimit;
  std::string base;  // x,y,z[,qx,qy,qz,qw]
};
// Adds the options; `args` must outlive the parse.
void AddArmOptions(CLI::App* sub, ArmArguments* args, bool required);
// Builds the arm and places its base; throws sddt::InputError.
Arm MakeArm(const ArmArguments& args);

// The JSON of `sddt execute` (joint_names, points[].positions, time_from_start, tool_path).
struct ExecutionFile {
  std::vector<std::string> joint_names;
  Eigen::VectorXd time_s;
  Eigen::MatrixXd positions;  // joints x points
  Eigen::Matrix3Xd tool_path_W;
};
// Throws sddt::InputError naming the file and the field.
ExecutionFile ReadExecutionFile(const std::string& path);

}  // namespace sddt::cli
