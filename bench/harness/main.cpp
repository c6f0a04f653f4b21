// `sddt-bench`: the experiment harness (bench_command.cpp, merge_command.cpp), run by `sddt bench`
// and `sddt bench-merge` or directly as `sddt-bench bench ...` / `sddt-bench bench-merge ...`.
#include "command.hpp"

int main(int argc, char** argv) {
  return sddt::cli::RunProgram(argc, argv, "sddt-bench: the sddt experiment harness",
                               "sddt-bench 0.1.0");
}
