// The subcommands that run in helper programs (helper_programs.hpp), as `sddt --help` lists them.
// main.cpp hands a line that starts with one to its program before anything is parsed (so the
// arguments arrive verbatim, a leading `--` included); these forwarders, which pass on what CLI11
// leaves (--help included), are the same hand-over for any line that reaches the parser.
#include <string>

#include "command.hpp"
#include "helper_programs.hpp"

namespace sddt::cli {
namespace {

Command SetupForwarder(CLI::App& app, const HelperCommand& helper) {
  const std::string name = helper.name, program = helper.program;
  CLI::App* sub = app.add_subcommand(
      name, std::string(helper.description) + " (runs " + program + "; see " + name + " --help)");
  sub->set_help_flag();  // --help goes to the helper with the rest
  sub->allow_extras();
  sub->prefix_command();
  return {sub,
          [sub, name, program]() -> int { RunHelperProgram(program, name, sub->remaining()); }};
}

[[maybe_unused]] const bool kRegistered = [] {
  for (const HelperCommand& helper : kHelperCommands) {
    Registry().push_back(
        {helper.name, [&helper](CLI::App& app) { return SetupForwarder(app, helper); }});
  }
  return true;
}();

}  // namespace
}  // namespace sddt::cli
