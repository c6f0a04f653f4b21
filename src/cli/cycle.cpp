// sddt cycle MODEL --samples N -o cycle.csv: the learned limit cycle in the sketch's 2D units.
#include <iomanip>
#include <iostream>
#include <sstream>

#include "sddt/atomic_file.hpp"
#include "command.hpp"
#include "sddt/model.hpp"
#include "sddt/policy.hpp"

namespace sddt::cli {
namespace {

Command SetupCycle(CLI::App& app) {
  struct Options {
    std::string model;
    int samples = 256;
    std::string output;
  };
  auto options = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "cycle", "Sample the learned limit cycle in the sketch's own 2D coordinates (header x,y)");
  Input(sub->add_option("MODEL", options->model, "Model file (JSON)")->required());
  sub->add_option("--samples", options->samples, "Points at equal phases of the base cycle")
      ->transform(IntegerIn(1, 100000000));
  Output(sub->add_option("-o,--output", options->output, "CSV file to write (x,y)")->required());
  return {sub, [options]() {
            const Policy policy(LoadModel(options->model));
            const Eigen::Matrix2Xd cycle = policy.LimitCycle(options->samples);
            std::ostringstream csv;
            csv << std::setprecision(17) << "x,y\n";
            for (Eigen::Index k = 0; k < cycle.cols(); ++k) {
              csv << cycle(0, k) << ',' << cycle(1, k) << '\n';
            }
            WriteFileAtomically(options->output, csv.str());
            std::cout << "wrote " << options->output << ": " << cycle.cols()
                      << " points of the learned limit cycle\n";
            return kExitOk;
          }};
}

}  // namespace
SDDT_REGISTER_COMMAND(cycle, SetupCycle);
}  // namespace sddt::cli
