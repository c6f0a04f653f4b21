// What every sddt program does first (sddt::cli::RunProgram): OpenBLAS's idle server threads,
// which spin for about 0.13 s after the library loads, are ended, and OpenBLAS starts them again
// when it is next asked for threaded work.
#include <dlfcn.h>

#include <filesystem>
#include <iterator>
#include <vector>

#include <gtest/gtest.h>

#include "command.hpp"

namespace sddt {
namespace {

// Threads of this process.
long ThreadCount() {
  const std::filesystem::directory_iterator tasks("/proc/self/task");
  return std::distance(begin(tasks), end(tasks));
}

using Dgemm = void (*)(const char*, const char*, const int*, const int*, const int*, const double*,
                       const double*, const int*, const double*, const int*, const double*,
                       double*, const int*);

// C = A B for A of ones and B of twos, n x n, through the process's BLAS: every entry is 2 n.
bool ProductIsRight(Dgemm dgemm, int n) {
  const double one = 1.0, zero = 0.0;
  std::vector<double> a(static_cast<std::size_t>(n) * n, 1.0), b(a.size(), 2.0), c(a.size(), 0.0);
  dgemm("N", "N", &n, &n, &n, &one, a.data(), &n, b.data(), &n, &zero, c.data(), &n);
  for (const double v : c) {
    if (v != 2.0 * n) return false;
  }
  return true;
}

TEST(CliStart, OpenBlasIdleThreadsAreEndedAndComeBackForThreadedWork) {
  const auto threads = reinterpret_cast<int (*)()>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  const auto dgemm = reinterpret_cast<Dgemm>(dlsym(RTLD_DEFAULT, "dgemm_"));
  if (threads == nullptr || dgemm == nullptr) GTEST_SKIP() << "this process's BLAS is not OpenBLAS";
  if (threads() < 2) GTEST_SKIP() << "OpenBLAS runs one thread here: it keeps no server threads";
  // A product large enough for OpenBLAS to split over its threads (they exist after it).
  constexpr int kN = 400;
  ASSERT_TRUE(ProductIsRight(dgemm, kN));
  const long with_servers = ThreadCount();

  cli::StopIdleBlasThreads();
  const long without = ThreadCount();
  EXPECT_EQ(without, with_servers - (threads() - 1));

  // Threaded work starts them again, and the result is still right.
  EXPECT_TRUE(ProductIsRight(dgemm, kN));
  EXPECT_EQ(ThreadCount(), with_servers);
  cli::StopIdleBlasThreads();  // twice in a row is harmless
  cli::StopIdleBlasThreads();
  EXPECT_EQ(ThreadCount(), without);
}

}  // namespace
}  // namespace sddt
