// The arm options and the execution file of the robot commands (robot_input.hpp).
#include "robot_input.hpp"

#include <fstream>
#include <sstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "sddt/error.hpp"

namespace sddt::cli {

std::string ParseNumberList(const std::string& text, const std::vector<std::size_t>& counts,
                            const std::string& expected, std::vector<double>* values) {
  std::vector<std::string> items;
  std::size_t begin = 0;
  for (std::size_t comma; (comma = text.find(',', begin)) != std::string::npos; begin = comma + 1)
    items.push_back(text.substr(begin, comma - begin));
  items.push_back(text.substr(begin));
  bool count_ok = counts.empty();
  for (std::size_t c : counts) count_ok = count_ok || items.size() == c;
  if (!count_ok) {
    return "expected " + expected + ", got " + std::to_string(items.size()) + " numbers in '" +
           text + "'";
  }
  values->clear();
  for (std::size_t i = 0; i < items.size(); ++i) {
    std::string canonical;
    double value = 0.0;
    const std::string error = ParseNumber(items[i], NumberSpec::Finite(), &canonical, &value);
    if (!error.empty()) return "number " + std::to_string(i + 1) + ": " + error;
    values->push_back(value);
  }
  return "";
}

CLI::Validator NumberListValidator(std::vector<std::size_t> counts, std::string expected) {
  return CLI::Validator(
      [counts, expected](std::string& value) {
        std::vector<double> values;
        return ParseNumberList(value, counts, expected, &values);
      },
      expected);
}

void AddArmOptions(CLI::App* sub, ArmArguments* a, bool required) {
  CLI::Option* robot =
      Input(sub->add_option("--robot", a->robot, "'panda' (Franka Emika Panda, bundled) or a URDF file"));
  if (required) robot->required();
  sub->add_option("--tool", a->tool,
                  "Panda tool frame: 'hand' (Franka Hand TCP, 0.1034 m past the flange) or "
                  "'flange'")
      ->check(CLI::IsMember({"hand", "flange"}))
      ->capture_default_str();
  sub->add_option("--base-link", a->base_link, "URDF: the chain's base link (default: the root)");
  sub->add_option("--tip-link", a->tip_link,
                  "URDF: the chain's tip link, the tool frame (default: the only leaf link)");
  sub->add_option("--acceleration-limit", a->acceleration_limit,
                  "URDF: every joint's acceleration limit (URDF has none), rad/s^2")
      ->transform(PositiveNumber())
      ->capture_default_str();
  sub->add_option("--base", a->base,
                  "Pose of the arm's base in world: x,y,z (m) or x,y,z,qx,qy,qz,qw")
      ->check(NumberListValidator({3, 7}, "x,y,z or x,y,z,qx,qy,qz,qw"));
}

Arm MakeArm(const ArmArguments& a) {
  Arm arm = a.robot == "panda"
                ? Arm::Panda(a.tool == "flange" ? Arm::PandaTool::kFlange : Arm::PandaTool::kHandTcp)
                : Arm::FromUrdfFile(a.robot, a.base_link, a.tip_link, a.acceleration_limit);
  if (!a.base.empty()) {
    std::vector<double> values;
    ParseNumberList(a.base, {3, 7}, "", &values);  // validated by CLI11
    Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
    X_WB.translation() << values[0], values[1], values[2];
    if (values.size() == 7) {
      const Eigen::Quaterniond quaternion(values[6], values[3], values[4], values[5]);
      if (!(quaternion.norm() > 1e-6)) {
        throw InputError("--base: the quaternion (qx, qy, qz, qw) must not be zero");
      }
      X_WB.linear() = quaternion.normalized().toRotationMatrix();
    }
    arm.set_X_WB(X_WB);
  }
  return arm;
}

ExecutionFile ReadExecutionFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read the execution file '" + path + "'");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not JSON (expected the JSON `sddt execute` writes): " + e.what());
  }
  ExecutionFile f;
  try {
    f.joint_names = j.at("joint_names").get<std::vector<std::string>>();
    const auto& points = j.at("points");
    const auto& path_json = j.at("tool_path");
    const Eigen::Index n = static_cast<Eigen::Index>(f.joint_names.size());
    const Eigen::Index m = static_cast<Eigen::Index>(points.size());
    if (static_cast<Eigen::Index>(path_json.size()) != m) {
      throw InputError(path + ": field 'tool_path' has " + std::to_string(path_json.size()) +
                       " points, 'points' " + std::to_string(m));
    }
    f.time_s.resize(m);
    f.positions.resize(n, m);
    f.tool_path_W.resize(3, m);
    for (Eigen::Index k = 0; k < m; ++k) {
      const auto& point = points.at(static_cast<std::size_t>(k));
      const std::vector<double> q = point.at("positions").get<std::vector<double>>();
      if (static_cast<Eigen::Index>(q.size()) != n) {
        throw InputError(path + ": field 'points[" + std::to_string(k) + "].positions' has " +
                         std::to_string(q.size()) + " values, expected " + std::to_string(n));
      }
      for (Eigen::Index i = 0; i < n; ++i) f.positions(i, k) = q[static_cast<std::size_t>(i)];
      f.time_s[k] = point.at("time_from_start").get<double>();
      const std::vector<double> p = path_json.at(static_cast<std::size_t>(k)).get<std::vector<double>>();
      if (p.size() != 3) {
        throw InputError(path + ": field 'tool_path[" + std::to_string(k) + "]' must be [x, y, z]");
      }
      f.tool_path_W.col(k) << p[0], p[1], p[2];
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not an execution file of `sddt execute`: " + e.what());
  }
  return f;
}

}  // namespace sddt::cli
