#include "command.hpp"

#include <algorithm>
#include <iostream>

#include "sddt/error.hpp"

namespace sddt::cli {

std::vector<CommandEntry>& Registry() {
  static std::vector<CommandEntry> registry;
  return registry;
}

int RunProgram(int argc, char** argv, const std::string& description, const std::string& version) {
  CLI::App app{description};
  app.require_subcommand(1);
  app.set_version_flag("--version", version);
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

}  // namespace sddt::cli
