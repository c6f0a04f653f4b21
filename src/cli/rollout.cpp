// sddt rollout MODEL --start x,y,z [--start ...] --duration T [--dt DT] [--method exact|rk4|dopri5]
//   -o traj.csv
#include <iomanip>
#include <iostream>
#include <sstream>

#include "sddt/atomic_file.hpp"
#include "command.hpp"
#include "sddt/model.hpp"
#include "sddt/policy.hpp"
#include "sddt/rollout.hpp"

namespace sddt::cli {
namespace {

// "x,y,z" -> three finite numbers (the number syntax of every option), or the reason why not.
std::string ParseStart(const std::string& text, Eigen::Vector3d* p) {
  const std::string expected = "expected three comma-separated numbers x,y,z";
  std::vector<std::string> items;
  std::size_t begin = 0;
  for (std::size_t comma; (comma = text.find(',', begin)) != std::string::npos; begin = comma + 1)
    items.push_back(text.substr(begin, comma - begin));
  items.push_back(text.substr(begin));
  if (items.size() != 3) {
    return expected + ", got " + std::to_string(items.size()) + " in '" + text + "'";
  }
  for (int i = 0; i < 3; ++i) {
    std::string canonical;
    const std::string error = ParseNumber(items[static_cast<std::size_t>(i)],
                                          NumberSpec::Finite(), &canonical, &(*p)[i]);
    if (!error.empty()) return "xyz"[i] + std::string(": ") + error;
  }
  return "";
}

Command SetupRollout(CLI::App& app) {
  struct Options {
    std::string model;
    std::vector<std::string> starts;
    double duration = 0.0;
    double dt = 0.01;
    std::string method = "exact";
    bool world = false;
    std::string output;
  };
  auto options = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "rollout", "Trajectories of the policy from one or more starts (by default its exact flow)");
  Input(sub->add_option("MODEL", options->model, "Model file (JSON)")->required());
  const CLI::Validator xyz(
      [](std::string& value) {
        Eigen::Vector3d p;
        return ParseStart(value, &p);
      },
      "x,y,z");
  sub->add_option("--start", options->starts,
                  "Start point x,y,z (surface frame, sketch units; world with --world); repeatable")
      ->required()
      ->allow_extra_args(false)
      ->check(xyz);
  sub->add_option("--duration", options->duration, "Integration time")
      ->required()
      ->transform(PositiveNumber());
  sub->add_option("--dt", options->dt, "Sample spacing (and RK4 step)")->transform(PositiveNumber());
  sub->add_option("--method", options->method,
                  "exact: the closed-form flow F(phi_t(F^-1(x0))) through the model (no step, "
                  "no error but rounding); rk4: fixed steps of --dt; dopri5: adaptive "
                  "Dormand-Prince (tolerances 1e-9)")
      ->check(CLI::IsMember({"exact", "rk4", "dopri5"}))
      ->capture_default_str();
  sub->add_flag("--world", options->world, "Starts and output in world coordinates (X_WS)");
  Output(sub->add_option("-o,--output", options->output, "CSV file to write (traj,t,x,y,z)")
             ->required());
  return {sub, [options]() {
            const Policy policy(LoadModel(options->model));
            Eigen::Matrix3Xd starts(3, static_cast<Eigen::Index>(options->starts.size()));
            for (std::size_t i = 0; i < options->starts.size(); ++i) {
              Eigen::Vector3d p;
              ParseStart(options->starts[i], &p);  // validated by CLI11
              starts.col(static_cast<Eigen::Index>(i)) = p;
            }
            RolloutOptions rollout;
            rollout.duration = options->duration;
            rollout.dt = options->dt;
            rollout.method = RolloutMethodFromString(options->method);
            rollout.world = options->world;
            const std::vector<Trajectory> trajectories = Rollout(policy, starts, rollout);
            std::ostringstream csv;
            csv << std::setprecision(17) << "traj,t,x,y,z\n";
            for (std::size_t j = 0; j < trajectories.size(); ++j) {
              const Trajectory& tr = trajectories[j];
              for (Eigen::Index k = 0; k < tr.t.size(); ++k) {
                csv << j << ',' << tr.t[k] << ',' << tr.x(0, k) << ',' << tr.x(1, k) << ','
                    << tr.x(2, k) << '\n';
              }
            }
            WriteFileAtomically(options->output, csv.str());
            std::cout << "wrote " << options->output << ": " << trajectories.size()
                      << " trajectories, " << (trajectories.empty() ? 0 : trajectories[0].t.size())
                      << " samples each (" << ToString(rollout.method) << ", "
                      << (rollout.world ? "world" : "surface") << " frame)\n";
            return kExitOk;
          }};
}

}  // namespace
SDDT_REGISTER_COMMAND(rollout, SetupRollout);
}  // namespace sddt::cli
