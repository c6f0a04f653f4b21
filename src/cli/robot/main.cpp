// `sddt-robot`: driving an arm with a policy (execute.cpp), run by `sddt execute`
// (helper_programs.hpp) or directly.
#include "command.hpp"

int main(int argc, char** argv) {
  return sddt::cli::RunProgram(argc, argv, "sddt-robot: the robot execution of sddt",
                               "sddt-robot 0.1.0");
}
