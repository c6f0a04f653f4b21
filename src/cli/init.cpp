// sddt init --radius R -o MODEL: an identity INN around a circle, i.e. the base system.
#include <iostream>

#include "command.hpp"
#include "sddt/model.hpp"

namespace sddt::cli {
namespace {

Command SetupInit(CLI::App& app) {
  struct Options {
    double radius = 1.0;
    std::vector<double> centre{0.0, 0.0};
    std::string output;
    InnArchitecture architecture;
  };
  auto options = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("init", "Write a model whose INN is the identity (the base system)");
  sub->add_option("--radius", options->radius, "Radius of the base cycle, in sketch units")
      ->transform(PositiveNumber());
  sub->add_option("--centre", options->centre, "Centre of the base cycle x,y")
      ->expected(2)
      ->delimiter(',')
      ->transform(FiniteNumber());
  // Any count the type holds: the architecture's own limits are checked when the model is built.
  constexpr auto kIntMax = static_cast<std::uint64_t>(std::numeric_limits<int>::max());
  sub->add_option("--blocks", options->architecture.blocks, "Coupling blocks")
      ->transform(IntegerIn(1, kIntMax));
  sub->add_option("--width", options->architecture.width, "Hidden units per subnet layer")
      ->transform(IntegerIn(1, kIntMax));
  sub->add_option("--depth", options->architecture.depth, "Hidden layers per subnet")
      ->transform(IntegerIn(1, kIntMax));
  sub->add_option("--fourier", options->architecture.fourier_frequencies,
                  "Fourier frequencies of the subnet inputs")
      ->transform(IntegerIn(0, kIntMax));
  Output(sub->add_option("-o,--output", options->output, "Model file to write")->required());
  return {sub, [options]() {
            const Model model = Model::Identity(
                options->radius, Eigen::Vector2d(options->centre[0], options->centre[1]),
                options->architecture);
            SaveModel(model, options->output);
            std::cout << "wrote " << options->output << ": identity INN ("
                      << model.architecture.Describe() << "), base radius " << options->radius << "\n";
            return kExitOk;
          }};
}

}  // namespace
SDDT_REGISTER_COMMAND(init, SetupInit);
}  // namespace sddt::cli
