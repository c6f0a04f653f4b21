// sddt execute MODEL --robot panda|URDF [--base x,y,z[,qx,qy,qz,qw]] [--start-joints q1,...]
//   --duration T [--rate HZ] [--speed M_PER_S] [--push t,dx,dy,dz] [--sketch SKETCH]
//   -o OUT.json|OUT.csv
#include <iostream>

#include "command.hpp"
#include "helper_programs.hpp"
#include "sddt/arm.hpp"
#include "sddt/atomic_file.hpp"
#include "sddt/error.hpp"
#include "sddt/execute.hpp"
#include "sddt/model.hpp"
#include "sddt/policy.hpp"
#include "robot_input.hpp"
#include "sketch_input.hpp"

namespace sddt::cli {
namespace {

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

Command SetupExecute(CLI::App& app) {
  struct Options {
    std::string model;
    ArmArguments arm;
    std::string start_joints;
    double duration = 0.0;
    double rate = ExecutionOptions().rate_hz;
    double speed = 0.0;
    std::string push;
    std::string sketch;
    std::string output;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("execute", HelperDescription("execute"));
  Input(sub->add_option("MODEL", o->model, "Model file (JSON); its X_WS places the surface in the "
                                           "world, its units are taken as metres")
            ->required());
  AddArmOptions(sub, &o->arm, true);
  sub->add_option("--start-joints", o->start_joints,
                  "Start joint positions q1,...,qn (default: the Panda's ready pose, a URDF "
                  "arm's mid-range)")
      ->check(NumberListValidator({}, "comma-separated joint positions"));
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
      ->check(NumberListValidator({4}, "t,dx,dy,dz"));
  Input(sub->add_option("--sketch", o->sketch,
                        "The sketch (sketch units = metres) for the tool path's Hausdorff distance "
                        "to it"));
  Output(sub->add_option("-o,--output", o->output,
                         "OUT.json (JointTrajectory-shaped: joint_names, points, tool_path, "
                         "report) or OUT.csv (time,q1..qn,qd1..qdn,x,y,z)")
             ->required());
  return {sub, [o]() {
            const Policy policy(LoadModel(o->model));
            const Arm arm = MakeArm(o->arm);
            std::vector<double> values;
            ExecutionOptions options;
            options.duration_s = o->duration;
            options.rate_hz = o->rate;
            options.speed_m_per_s = o->speed;
            if (!o->start_joints.empty()) {
              ParseNumberList(o->start_joints, {}, "", &values);
              options.start_joints = Eigen::Map<const Eigen::VectorXd>(
                  values.data(), static_cast<Eigen::Index>(values.size()));
            }
            if (!o->push.empty()) {
              ParseNumberList(o->push, {4}, "", &values);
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
