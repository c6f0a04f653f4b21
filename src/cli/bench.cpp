// `sddt bench` and `sddt bench-merge`: the experiment harness lives in bench/harness/ (the program
// `sddt-bench`, installed beside `sddt`); these subcommands hand their arguments to it unchanged,
// so the product program links none of the harness.
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "sddt/error.hpp"

namespace sddt::cli {
namespace {

// The directory of the running program, from /proc/self/exe (Linux).
std::string ProgramDirectory() {
  char buffer[PATH_MAX];
  const ssize_t size = ::readlink("/proc/self/exe", buffer, sizeof buffer - 1);
  if (size <= 0) return ".";
  std::string path(buffer, static_cast<std::size_t>(size));
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

[[noreturn]] void ExecHarness(const std::string& subcommand, const std::vector<std::string>& args) {
  const std::string harness = ProgramDirectory() + "/sddt-bench";
  std::vector<std::string> words = {harness, subcommand};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  ::execv(harness.c_str(), argv.data());
  throw Error("cannot run the bench harness '" + harness + "': " + std::strerror(errno) +
              " (it is built and installed beside sddt)");
}

Command SetupForwarder(CLI::App& app, const std::string& name, const std::string& description) {
  auto args = std::make_shared<std::vector<std::string>>();
  CLI::App* sub = app.add_subcommand(name, description + " (runs sddt-bench; see " + name +
                                               " --help)");
  sub->set_help_flag();  // --help goes to the harness with the rest
  sub->allow_extras();
  sub->prefix_command();
  return {sub, [sub, name]() -> int {
            ExecHarness(name, sub->remaining());
          }};
}

Command SetupBench(CLI::App& app) {
  return SetupForwarder(app, "bench",
                        "Fit and evaluate every (shape, solver, seed) of a silhouette dataset");
}
Command SetupBenchMerge(CLI::App& app) {
  return SetupForwarder(app, "bench-merge",
                        "Join the CSVs of sharded sddt bench runs and rewrite the summary");
}

}  // namespace
SDDT_REGISTER_COMMAND(bench, SetupBench);
SDDT_REGISTER_COMMAND(bench_merge, SetupBenchMerge);
}  // namespace sddt::cli
