// The `sddt` command-line program: dispatches to the registered subcommands and maps errors onto
// the exit codes in command.hpp.
#include <algorithm>
#include <iostream>

#include "cli/command.hpp"
#include "sddt/error.hpp"

namespace sddt::cli {
std::vector<CommandEntry>& Registry() {
  static std::vector<CommandEntry> registry;
  return registry;
}
}  // namespace sddt::cli

int main(int argc, char** argv) {
  using namespace sddt::cli;
  CLI::App app{"sddt: orbitally stable robot policies from one closed sketch"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "sddt 0.1.0");
  auto& registry = Registry();
  std::sort(registry.begin(), registry.end(),
            [](const CommandEntry& a, const CommandEntry& b) { return a.name < b.name; });
  std::vector<Command> commands;
  for (auto& entry : registry) commands.push_back(entry.setup(app));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }
  try {
    for (auto& command : commands) {
      if (command.app->parsed()) return command.run();
    }
  } catch (const sddt::InadmissibleSketch& e) {
    std::cerr << "sddt: error: " << e.what() << "\n";
    return kExitInadmissible;
  } catch (const sddt::Error& e) {
    std::cerr << "sddt: error: " << e.what() << "\n";
    return kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "sddt: internal error: " << e.what() << "\n";
    return kExitFailure;
  }
  return kExitUsage;
}
