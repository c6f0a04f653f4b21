#pragma once
// Running the sddt program from a test: the exit status, stdout and stderr of one command line,
// and a fixture with a fresh scratch directory per test.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace sddt::testing {

struct CliResult {
  int code = -1;  // the exit status, -1 when the program did not exit normally
  std::string out, err;
};

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `sddt ARGS` through the shell (quote paths in ARGS as needed), `env` prefixed to the command
// (e.g. "DISPLAY="); stdout and stderr pass through files in `scratch`.
inline CliResult RunSddt(const std::string& args, const std::filesystem::path& scratch,
                         const std::string& env = "") {
  const std::string out = (scratch / "stdout.txt").string();
  const std::string err = (scratch / "stderr.txt").string();
  const std::string command = env + " '" + std::string(SDDT_CLI_PATH) + "' " + args + " >'" + out +
                              "' 2>'" + err + "'";
  const int status = std::system(command.c_str());
  CliResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadFile(out);
  r.err = ReadFile(err);
  return r;
}

// A scratch directory named after the test (removed afterwards) and Run() inside it.
class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           (std::string("sddt_") + info->test_suite_name() + "_" + std::to_string(::getpid()) +
            "_" + info->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  CliResult Run(const std::string& args, const std::string& env = "") const {
    return RunSddt(args, dir_, env);
  }

  std::filesystem::path dir_;
};

}  // namespace sddt::testing
