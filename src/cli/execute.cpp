// sddt execute MODEL --robot panda|URDF [--base x,y,z[,qx,qy,qz,qw]] [--start-joints q1,...]
//   --duration T [--rate HZ] [--speed M_PER_S] [--push t,dx,dy,dz] [--sketch SKETCH]
//   -o OUT.json|OUT.csv
#include <iostream>

#include "command.hpp"
#include "sddt/arm.hpp"
#include "sddt/atomic_file.hpp"
#include "sddt/error.hpp"
#include "sddt/execute.hpp"
#include "sddt/model.hpp"
#include "sddt/policy.hpp"
#include "sketch_input.hpp"

namespace sddt::cli {
namespace {

// "a,b,c" -> finite numbers, as many as one of `counts` allows (empty: any positive count), or
// the reason why not.
std::string ParseList(const std::string& text, const std::vector<std::size_t>& counts,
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

CLI::Validator ListValidator(std::vector<std::size_t> counts, std::string expected) {
  return CLI::Validator(
      [counts, expected](std::string& value) {
        std::vector<double> values;
        return ParseList(value, counts, expected, &values);
      },
      expected);
}

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

Command SetupExecute(CLI::App& app) {
  struct Options {
    std::string model;
    std::string robot;
    std::string tool = "hand";
    std::string base_link, tip_link;
    double acceleration_limit = Arm::kDefaultUrdfAccelerationLimit;
    std::string base;
    std::string start_joints;
    double duration = 0.0;
    double rate = ExecutionOptions().rate_hz;
    double speed = 0.0;
    std::string push;
    std::string sketch;
    std::string output;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "execute", "Drive a kinematic arm with the policy: the tool on the learned cycle, normal to "
                 "the surface, inside the joint limits");
  Input(sub->add_option("MODEL", o->model, "Model file (JSON); its X_WS places the surface in the "
                                           "world, its units are taken as metres")
            ->required());
  Input(sub->add_option("--robot", o->robot,
                        "'panda' (Franka Emika Panda, bundled) or a URDF file")
            ->required());
  sub->add_option("--tool", o->tool,
                  "Panda tool frame: 'hand' (Franka Hand TCP, 0.1034 m past the flange) or "
                  "'flange'")
      ->check(CLI::IsMember({"hand", "flange"}))
      ->capture_default_str();
  sub->add_option("--base-link", o->base_link, "URDF: the chain's base link (default: the root)");
  sub->add_option("--tip-link", o->tip_link,
                  "URDF: the chain's tip link, the tool frame (default: the only leaf link)");
  sub->add_option("--acceleration-limit", o->acceleration_limit,
                  "URDF: every joint's acceleration limit (URDF has none), rad/s^2")
      ->transform(PositiveNumber())
      ->capture_default_str();
  sub->add_option("--base", o->base,
                  "Pose of the arm's base in world: x,y,z (m) or x,y,z,qx,qy,qz,qw")
      ->check(ListValidator({3, 7}, "x,y,z or x,y,z,qx,qy,qz,qw"));
  sub->add_option("--start-joints", o->start_joints,
                  "Start joint positions q1,...,qn (default: the Panda's ready pose, a URDF "
                  "arm's mid-range)")
      ->check(ListValidator({}, "comma-separated joint positions"));
  sub->add_option("--duration", o->duration, "Run time, s")->required()->transform(PositiveNumber());
  sub->add_option("--rate", o->rate, "Control rate, Hz")
      ->transform(NumberIn(1.0, 100000.0))
      ->capture_default_str();
  sub->add_option("--speed", o->speed,
                  "Mean tangential speed along the learned cycle, m/s (a positive time rescaling "
                  "of the field; default: the field as it is)")
      ->transform(PositiveNumber());
  sub->add_option("--push", o->push,
                  "At time t, displace the tool by (dx, dy, dz) m in world: t,dx,dy,dz")
      ->check(ListValidator({4}, "t,dx,dy,dz"));
  Input(sub->add_option("--sketch", o->sketch,
                        "The sketch (sketch units = metres) for the tool path's Hausdorff distance "
                        "to it"));
  Output(sub->add_option("-o,--output", o->output,
                         "OUT.json (JointTrajectory-shaped: joint_names, points, tool_path, "
                         "report) or OUT.csv (time,q1..qn,qd1..qdn,x,y,z)")
             ->required());
  return {sub, [o]() {
            const Policy policy(LoadModel(o->model));
            Arm arm = o->robot == "panda"
                          ? Arm::Panda(o->tool == "flange" ? Arm::PandaTool::kFlange
                                                           : Arm::PandaTool::kHandTcp)
                          : Arm::FromUrdfFile(o->robot, o->base_link, o->tip_link,
                                              o->acceleration_limit);
            std::vector<double> values;
            if (!o->base.empty()) {
              ParseList(o->base, {3, 7}, "", &values);  // validated by CLI11
              Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
              X_WB.translation() << values[0], values[1], values[2];
              if (values.size() == 7) {
                Eigen::Quaterniond quaternion(values[6], values[3], values[4], values[5]);
                if (!(quaternion.norm() > 1e-6)) {
                  throw InputError("--base: the quaternion (qx, qy, qz, qw) must not be zero");
                }
                X_WB.linear() = quaternion.normalized().toRotationMatrix();
              }
              arm.set_X_WB(X_WB);
            }
            ExecutionOptions options;
            options.duration_s = o->duration;
            options.rate_hz = o->rate;
            options.speed_m_per_s = o->speed;
            if (!o->start_joints.empty()) {
              ParseList(o->start_joints, {}, "", &values);
              options.start_joints = Eigen::Map<const Eigen::VectorXd>(
                  values.data(), static_cast<Eigen::Index>(values.size()));
            }
            if (!o->push.empty()) {
              ParseList(o->push, {4}, "", &values);
              options.push = true;
              options.push_time_s = values[0];
              options.push_W << values[1], values[2], values[3];
              if (!(values[0] >= 0.0 && values[0] < o->duration)) {
                throw InputError("--push: the time " + ShortestNumber(values[0]) +
                                 " s must be in [0, --duration)");
              }
            }
            if (!o->sketch.empty()) options.sketch = LoadSketchInput(o->sketch).points;
            const ExecutionResult result = Execute(policy, arm, options);
            const bool csv = EndsWith(o->output, ".csv");
            WriteFileAtomically(o->output, csv ? ExecutionToCsv(result) : ExecutionToJson(result));
            std::cout << "wrote " << o->output << ": " << arm.name() << ", "
                      << result.time_s.size() << " points (" << (csv ? "CSV" : "JSON") << ")\n"
                      << result.report.BriefReport() << "\n";
            if (csv) std::cout << ReportToJson(result.report) << "\n";
            return kExitOk;
          }};
}

}  // namespace
SDDT_REGISTER_COMMAND(execute, SetupExecute);
}  // namespace sddt::cli
