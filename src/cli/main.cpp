// The `sddt` command-line program: the subcommands registered by the files of src/cli/.
#include <iostream>
#include <string>
#include <vector>

#include "command.hpp"
#include "helper_programs.hpp"
#include "sddt/error.hpp"

int main(int argc, char** argv) {
  // A helper's subcommand first on the line goes to its program before anything is parsed here:
  // its arguments arrive verbatim (a leading `--` included, which CLI11 would take for its own).
  if (const sddt::cli::HelperCommand* helper =
          argc >= 2 ? sddt::cli::FindHelperCommand(argv[1]) : nullptr) {
    try {
      sddt::cli::RunHelperProgram(helper->program, helper->name,
                                  std::vector<std::string>(argv + 2, argv + argc));
    } catch (const sddt::Error& e) {
      std::cerr << "sddt: error: " << e.what() << "\n";
      return sddt::cli::kExitFailure;
    }
  }
  return sddt::cli::RunProgram(argc, argv,
                               "sddt: orbitally stable robot policies from one closed sketch",
                               "sddt 0.1.0");
}
