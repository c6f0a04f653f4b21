#pragma once
// Subcommand registry of the `sddt` program (and of `sddt-bench`, the harness in bench/): each
// file registers its subcommands with SDDT_REGISTER_COMMAND, so subcommands live one per file.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace sddt::cli {

// Exit codes shared by every subcommand.
enum ExitCode : int {
  kExitOk = 0,
  kExitFailure = 1,       // bad input, unreadable file, solver failure
  kExitUsage = 2,         // command-line usage error
  kExitInadmissible = 3,  // the sketch is not a simple closed curve
  kExitPoorFit = 4,       // `fit --strict`: the fit's verdict is poor (no model written)
};

// A registered subcommand: the CLI11 subcommand and the action to run when it was selected. The
// action returns the exit code; sddt::Error thrown from it prints "sddt: error: ..." and exits 1.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};
// Adds the subcommand (with its options) to the program's app.
using CommandSetup = std::function<Command(CLI::App& app)>;

struct CommandEntry {
  std::string name;
  CommandSetup setup;
};
std::vector<CommandEntry>& Registry();

// Parses the command line against every registered subcommand, runs the chosen one and maps
// errors onto the exit codes above ("sddt: error: ..." on stderr).
int RunProgram(int argc, char** argv, const std::string& description, const std::string& version);

struct Registrar {
  Registrar(const char* name, CommandSetup setup) { Registry().push_back({name, std::move(setup)}); }
};

}  // namespace sddt::cli

#define SDDT_REGISTER_COMMAND(name, setup_function) \
  static const ::sddt::cli::Registrar sddt_registrar_##name(#name, setup_function)
