#pragma once
// Subcommand registry of the `sddt` program and of its helper programs (`sddt-viz`, `sddt-robot`,
// `sddt-bench`): each file registers its subcommands with SDDT_REGISTER_COMMAND, so subcommands
// live one per file.
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "numbers.hpp"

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

// Validators of numeric options (numbers.hpp): one wording for every subcommand, e.g. "--samples:
// 'abc' is not an integer (expected an integer from 8 to 100000)", bounds printed short ("1e-9").
// Add them with ->transform(), not ->check() (which hides a validator's rewrite): they rewrite
// the text into plain decimal, so what CLI11 then converts is what was checked ("010" is ten, not
// octal eight; "1e5" is 100000). The bounds must fit the option's type.
CLI::Validator Number(const NumberSpec& spec);
CLI::Validator IntegerIn(std::int64_t min, std::uint64_t max);
CLI::Validator NumberIn(double min, double max);
CLI::Validator PositiveNumber();
CLI::Validator NonNegativeNumber();
CLI::Validator FiniteNumber();
// Any value of the integer type T (for seeds and the like).
template <typename T>
CLI::Validator AnyInteger() {
  return IntegerIn(static_cast<std::int64_t>(std::numeric_limits<T>::min()),
                   static_cast<std::uint64_t>(std::numeric_limits<T>::max()));
}

// Declares an option (or positional) whose values name files the subcommand reads (Input) or
// writes (Output; OutputDirectory: the directory it writes `files` into). Before the subcommand
// runs, the framework refuses (exit 2) an output that is the same file as an input or as another
// output, however spelled (st_dev and st_ino when it exists, through links); character devices
// such as /dev/null are exempt. When an output is standard output ("-", /dev/stdout), what the
// subcommand prints to stdout goes to stderr instead, so stdout carries the file alone.
CLI::Option* Input(CLI::Option* option);
CLI::Option* Output(CLI::Option* option);
CLI::Option* OutputDirectory(CLI::Option* option, std::vector<std::string> files);

// Makes OpenBLAS run on the calling thread: its server threads, which spin for about 0.13 s after
// the library loads and after every threaded call (see command.cpp), end and do not come back.
// No-op under another BLAS. Call it while no other thread can be inside BLAS: RunProgram calls it
// before it parses the command line.
void MakeBlasSingleThreaded();

// Parses the command line against every registered subcommand, runs the chosen one and maps
// errors onto the exit codes above ("sddt: error: ..." on stderr).
int RunProgram(int argc, char** argv, const std::string& description, const std::string& version);

struct Registrar {
  Registrar(const char* name, CommandSetup setup) { Registry().push_back({name, std::move(setup)}); }
};

}  // namespace sddt::cli

#define SDDT_REGISTER_COMMAND(name, setup_function) \
  static const ::sddt::cli::Registrar sddt_registrar_##name(#name, setup_function)
