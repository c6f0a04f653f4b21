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
  if (size <= 0) {
    // Not "." : that would run whatever helper the current directory holds.
    throw Error(std::string("cannot find the directory of the running program (/proc/self/exe: ") +
                std::strerror(errno) + ")");
  }
  std::string path(buffer, static_cast<std::size_t>(size));
  const auto slash = path.rfind('/');
  if (slash == std::string::npos) throw Error("/proc/self/exe is not a path: " + path);
  return path.substr(0, slash);
}

}  // namespace

const HelperCommand* FindHelperCommand(const std::string& name) {
  for (const HelperCommand& command : kHelperCommands) {
    if (name == command.name) return &command;
  }
  return nullptr;
}

std::string HelperDescription(const std::string& name) {
  if (const HelperCommand* command = FindHelperCommand(name)) return command->description;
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
  const int error = errno;  // before anything else can change it
  throw Error("cannot run '" + path + "' for `sddt " + subcommand + "`: " + std::strerror(error) +
              " (" + program + " is built and installed beside sddt)");
}

}  // namespace sddt::cli
