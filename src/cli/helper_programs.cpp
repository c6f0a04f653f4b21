#include "helper_programs.hpp"

#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <stdexcept>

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

}  // namespace

std::string HelperDescription(const std::string& name) {
  for (const HelperCommand& command : kHelperCommands) {
    if (name == command.name) return command.description;
  }
  throw std::logic_error("no helper subcommand '" + name + "'");
}

void RunHelperProgram(const std::string& program, const std::string& subcommand,
                      const std::vector<std::string>& args) {
  const std::string path = ProgramDirectory() + "/" + program;
  // argv[0] "sddt": the helper's usage and help then name the command the user typed.
  std::vector<std::string> words = {"sddt", subcommand};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  ::execv(path.c_str(), argv.data());
  throw Error("cannot run '" + path + "' for `sddt " + subcommand + "`: " + std::strerror(errno) +
              " (" + program + " is built and installed beside sddt)");
}

}  // namespace sddt::cli
