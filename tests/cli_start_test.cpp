// What every sddt program does before it parses its command line (sddt::cli::RunProgram): BLAS
// runs on the calling thread. OpenBLAS's server threads, which spin for about 0.13 s after the
// library loads and after every threaded call, are ended and do not come back.
#include <dlfcn.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <iterator>
#include <optional>
#include <thread>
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

// The thread count once it is `expected`, or after 2 s: a thread that has been joined can stay
// listed for a moment.
long ThreadCountSettlingAt(long expected) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  long count = ThreadCount();
  while (count != expected && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    count = ThreadCount();
  }
  return count;
}

using Dgemm = void (*)(const char*, const char*, const int*, const int*, const int*, const double*,
                       const double*, const int*, const double*, const int*, const double*,
                       double*, const int*);

struct OpenBlas {
  int (*threads)() = nullptr;
  Dgemm dgemm = nullptr;
};

// This process's OpenBLAS when it runs on pthreads (not sequential, not OpenMP), with its own
// dgemm_ (another libblas.so.3 may come first in the search order).
std::optional<OpenBlas> PthreadsOpenBlas() {
  OpenBlas blas;
  blas.threads = reinterpret_cast<int (*)()>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  const auto parallel = reinterpret_cast<int (*)()>(dlsym(RTLD_DEFAULT, "openblas_get_parallel"));
  Dl_info info;
  if (blas.threads == nullptr || parallel == nullptr || parallel() != 1 ||
      dladdr(reinterpret_cast<void*>(blas.threads), &info) == 0 || info.dli_fname == nullptr) {
    return std::nullopt;
  }
  void* library = dlopen(info.dli_fname, RTLD_LAZY | RTLD_NOLOAD);
  if (library == nullptr) return std::nullopt;
  blas.dgemm = reinterpret_cast<Dgemm>(dlsym(library, "dgemm_"));
  dlclose(library);  // the process still holds it
  if (blas.dgemm == nullptr) return std::nullopt;
  return blas;
}

// C = A B for A of ones and B of twos, n x n: every entry is 2 n.
bool ProductIsRight(Dgemm dgemm, int n) {
  const double one = 1.0, zero = 0.0;
  std::vector<double> a(static_cast<std::size_t>(n) * n, 1.0), b(a.size(), 2.0), c(a.size(), 0.0);
  dgemm("N", "N", &n, &n, &n, &one, a.data(), &n, b.data(), &n, &zero, c.data(), &n);
  for (const double v : c) {
    if (v != 2.0 * n) return false;
  }
  return true;
}

TEST(CliStart, BlasRunsOnTheCallingThread) {
  const std::optional<OpenBlas> blas = PthreadsOpenBlas();
  if (!blas) GTEST_SKIP() << "this process's BLAS is not OpenBLAS on pthreads";
  const int threads = blas->threads();
  if (threads < 2) GTEST_SKIP() << "OpenBLAS runs one thread here: it keeps no server threads";
  // A product large enough for OpenBLAS to split over its threads (they exist after it).
  constexpr int kN = 400;
  ASSERT_TRUE(ProductIsRight(blas->dgemm, kN));
  const long with_servers = ThreadCount();
  const long without = with_servers - (threads - 1);

  // A program whose one command counts the threads it runs with.
  long during = -1;
  const cli::Registrar probe("blas-probe", [&](CLI::App& app) {
    cli::Command command;
    command.app = app.add_subcommand("blas-probe", "counts this process's threads");
    command.run = [&] {
      during = ThreadCountSettlingAt(without);
      return cli::kExitOk;
    };
    return command;
  });
  char program[] = "sddt", subcommand[] = "blas-probe";
  char* argv[] = {program, subcommand, nullptr};
  const int code = cli::RunProgram(2, argv, "test program", "0");
  // The registry outlives this test; the command refers to its locals.
  auto& registry = cli::Registry();
  registry.erase(std::remove_if(registry.begin(), registry.end(),
                                [](const cli::CommandEntry& e) { return e.name == "blas-probe"; }),
                 registry.end());
  ASSERT_EQ(code, cli::kExitOk);
  EXPECT_EQ(during, without) << "threads before the program: " << with_servers;
  EXPECT_EQ(blas->threads(), 1);

  // BLAS still works, on this thread: no server thread comes back.
  EXPECT_TRUE(ProductIsRight(blas->dgemm, kN));
  EXPECT_EQ(ThreadCount(), without);
}

}  // namespace
}  // namespace sddt
