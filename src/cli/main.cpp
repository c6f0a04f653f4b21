// The `sddt` command-line program: the subcommands registered by the files of src/cli/.
#include <malloc.h>

#include "command.hpp"

int main(int argc, char** argv) {
  // The minimax finish allocates and frees buffers of tens of megabytes on every iteration (the
  // live terms' Jacobian rows and their scaled copies). Above glibc's mmap threshold each was a
  // fresh mapping, faulted in and zeroed page by page by the kernel: 6 to 10 % of a paper
  // shape's whole fit. Kept in the heap they are reused. 32 MiB is the largest threshold glibc
  // takes. This process's choice only: the libraries never change the allocator's settings.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 128 << 20);
  return sddt::cli::RunProgram(argc, argv,
                               "sddt: orbitally stable robot policies from one closed sketch",
                               "sddt 0.1.0");
}
