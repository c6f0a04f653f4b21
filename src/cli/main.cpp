// The `sddt` command-line program: the subcommands registered by the files of src/cli/.
#include "command.hpp"

int main(int argc, char** argv) {
  return sddt::cli::RunProgram(argc, argv,
                               "sddt: orbitally stable robot policies from one closed sketch",
                               "sddt 0.1.0");
}
