// sddt info MODEL [--json]: what a model file holds and its stability certificate.
#include <iomanip>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "sddt/floquet.hpp"
#include "sddt/model.hpp"
#include "sddt/model_report.hpp"
#include "sddt/policy.hpp"

namespace sddt::cli {
namespace {

std::string Text(const std::string& path, const Model& model, const FloquetReport& floquet) {
  std::ostringstream out;
  out << std::setprecision(10);
  const BaseSystemParams& b = model.base;
  out << "model:          " << path << "\n";
  out << "architecture:   " << model.architecture.Describe() << "\n";
  out << "parameters:     " << model.parameters.size() << "\n";
  out << "base system:    mu " << b.mu << ", alpha " << b.alpha << ", radius " << b.radius
      << ", centre (" << b.centre.x() << ", " << b.centre.y() << "), angular speed "
      << b.angular_speed << ", " << (b.direction > 0 ? "counter-clockwise" : "clockwise")
      << ", period " << b.Period() << "\n";
  out << "normalisation:  centre (" << model.normalisation.centre.x() << ", "
      << model.normalisation.centre.y() << "), scale " << model.normalisation.scale
      << " sketch units\n";
  out << "surface frame:  X_WS =\n";
  const Eigen::Matrix4d& T = model.X_WS.matrix();
  for (int r = 0; r < 4; ++r) {
    out << "   ";
    for (int c = 0; c < 4; ++c) out << " " << std::setw(14) << T(r, c);
    out << "\n";
  }
  if (!model.provenance_json.empty()) out << "provenance:     " << model.provenance_json << "\n";
  out << floquet.ToText();
  return out.str();
}

std::string Json(const Model& model, const FloquetReport& floquet) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(ModelInfoJson(model));
  j["floquet"] = nlohmann::ordered_json::parse(FloquetJson(floquet));
  return j.dump(2) + "\n";
}

Command SetupInfo(CLI::App& app) {
  struct Options {
    std::string model;
    bool json = false;
    double tolerance = 1e-4;
  };
  auto options = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "info", "Describe a model: architecture, base system, surface frame, Floquet multipliers");
  Input(sub->add_option("MODEL", options->model, "Model file (JSON)")->required());
  sub->add_flag("--json", options->json, "Print the description as JSON");
  sub->add_option("--tolerance", options->tolerance,
                  "Tolerance on the Floquet multipliers (exponents: scaled by max(1, 2 mu, alpha))")
      ->transform(PositiveNumber());
  return {
      sub, [options]() {
        const Model model = LoadModel(options->model);
        const Policy policy(model);
        const FloquetReport floquet = ComputeFloquet(policy, options->tolerance);
        std::cout << (options->json ? Json(model, floquet) : Text(options->model, model, floquet));
        return kExitOk;
      }};
}

}  // namespace
SDDT_REGISTER_COMMAND(info, SetupInfo);
}  // namespace sddt::cli
