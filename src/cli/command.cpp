#include "command.hpp"

#include <dlfcn.h>
#include <malloc.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>

#include "sddt/atomic_file.hpp"
#include "sddt/error.hpp"

namespace sddt::cli {
namespace {

struct FileOption {
  CLI::Option* option = nullptr;
  bool output = false;
  std::vector<std::string> files;  // OutputDirectory: the files written into it
};

std::vector<FileOption>& FileOptions() {
  static std::vector<FileOption> options;
  return options;
}

// One file named on the command line, as it will be opened.
struct NamedFile {
  std::string label;  // "--output 'x.csv'", "SKETCH 'x.csv'"
  std::string path;
  bool output = false;
  bool exists = false, character_device = false;
  dev_t device = 0;
  ino_t inode = 0;
  std::string lexical;  // absolute and normalised, for names that do not exist yet
};

NamedFile Identify(std::string label, std::string path, bool output) {
  NamedFile f;
  f.label = std::move(label);
  f.path = std::move(path);
  f.output = output;
  struct stat st {};
  // "-" is standard output for an output (an input reads a file of that name).
  const bool standard_output = output && IsStandardOutput(f.path);
  if (standard_output ? ::fstat(STDOUT_FILENO, &st) == 0 : ::stat(f.path.c_str(), &st) == 0) {
    f.exists = true;
    f.character_device = S_ISCHR(st.st_mode);
    f.device = st.st_dev;
    f.inode = st.st_ino;
  } else {
    std::error_code error;
    f.lexical = standard_output ? "-" : std::filesystem::weakly_canonical(
                                            std::filesystem::absolute(f.path, error), error)
                                            .lexically_normal()
                                            .string();
    if (error) f.lexical = f.path;
  }
  return f;
}

bool SameFile(const NamedFile& a, const NamedFile& b) {
  if (a.exists != b.exists) return false;
  // Writing /dev/null or a terminal twice destroys nothing.
  if (a.exists) return a.device == b.device && a.inode == b.inode && !a.character_device;
  return a.lexical == b.lexical;
}

std::vector<std::string> Values(const CLI::Option* option) {
  if (option->count() > 0) return option->results();
  // An output with a default (sketch -o .) writes there when not given.
  const std::string fallback = option->get_default_str();
  return fallback.empty() ? std::vector<std::string>{} : std::vector<std::string>{fallback};
}

std::vector<NamedFile> DeclaredFiles(CLI::App* app) {
  const std::vector<CLI::Option*> options = app->get_options();
  std::vector<NamedFile> files;
  for (const FileOption& declared : FileOptions()) {
    if (std::find(options.begin(), options.end(), declared.option) == options.end()) continue;
    const std::string name = declared.option->get_name();
    const bool has_values = declared.option->count() > 0;
    if (!declared.output && !has_values) continue;
    for (const std::string& value : Values(declared.option)) {
      if (declared.files.empty()) {
        files.push_back(Identify(name + " '" + value + "'", value, declared.output));
        continue;
      }
      for (const std::string& file : declared.files) {
        const std::string path = (std::filesystem::path(value) / file).string();
        files.push_back(Identify(name + " '" + value + "' (its " + file + ")", path, true));
      }
    }
  }
  return files;
}

// The subcommand's outputs against its inputs and each other; "" when they are all distinct.
std::string CheckFiles(const std::vector<NamedFile>& files) {
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (!files[i].output) continue;
    for (std::size_t j = 0; j < files.size(); ++j) {
      if (j == i || !SameFile(files[i], files[j])) continue;
      if (!files[j].output) {
        return files[i].label + " is the same file as the input " + files[j].label +
               "; refusing to overwrite an input: write the output to another file";
      }
      if (j > i) {
        return files[j].label + " and " + files[i].label +
               " are the same file; give each output its own name";
      }
    }
  }
  return "";
}

// While an output is standard output, std::cout goes to stderr.
class StdoutToStderr {
 public:
  explicit StdoutToStderr(bool active)
      : saved_(active ? std::cout.rdbuf(std::cerr.rdbuf()) : nullptr) {}
  ~StdoutToStderr() {
    if (saved_ != nullptr) std::cout.rdbuf(saved_);
  }
  StdoutToStderr(const StdoutToStderr&) = delete;
  StdoutToStderr& operator=(const StdoutToStderr&) = delete;

 private:
  std::streambuf* saved_;
};

// The minimax finish allocates and frees buffers of tens of megabytes on every iteration (the live
// terms' Jacobian rows and their scaled copies). Above glibc's mmap threshold each was a fresh
// mapping, faulted in and zeroed page by page by the kernel: 6 to 10 % of a paper shape's whole
// fit (bench/results/process_overheads/). Kept in the heap they are reused. 32 MiB is the largest
// threshold glibc takes. The programs' choice only: the libraries never change the allocator.
void KeepLargeBuffersInTheHeap() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 128 << 20);
}

}  // namespace

// Debian's libblas.so.3 is OpenBLAS (pthreads), which OpenCV and Ipopt load. At load it starts a
// thread per core that spins on sched_yield for about 0.13 s, waiting for work, and again after
// every threaded call. Under `--threads 2` the spin at start took the second core from the fit's
// pass worker; under `--solver ipopt` MUMPS's calls woke it again and again (a star fit took 61 s
// of CPU instead of 33), and the result of a threaded BLAS call depends on the thread count, so
// an ipopt fit depended on the machine's cores (bench/results/threads/). The problems BLAS sees
// here are small: it runs on the calling thread. blas_thread_shutdown_ is OpenBLAS's own (its
// fork handler's): it ends the threads, and one thread keeps them from coming back. A BLAS other
// than OpenBLAS lacks both functions: nothing to do.
void MakeBlasSingleThreaded() {
  const auto set_threads =
      reinterpret_cast<void (*)(int)>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  if (set_threads) set_threads(1);
  const auto shutdown = reinterpret_cast<int (*)()>(dlsym(RTLD_DEFAULT, "blas_thread_shutdown_"));
  if (shutdown) shutdown();
}

std::vector<CommandEntry>& Registry() {
  static std::vector<CommandEntry> registry;
  return registry;
}

CLI::Validator Number(const NumberSpec& spec) {
  return CLI::Validator(
      [spec](std::string& text) {
        std::string canonical;
        const std::string error = ParseNumber(text, spec, &canonical);
        if (error.empty()) text = canonical;
        return error;
      },
      DescribeNumber(spec));
}

CLI::Validator IntegerIn(std::int64_t min, std::uint64_t max) {
  return Number(NumberSpec::Integer(min, max));
}
CLI::Validator NumberIn(double min, double max) { return Number(NumberSpec::Real(min, max)); }
CLI::Validator PositiveNumber() { return Number(NumberSpec::Positive()); }
CLI::Validator NonNegativeNumber() { return Number(NumberSpec::NonNegative()); }
CLI::Validator FiniteNumber() { return Number(NumberSpec::Finite()); }

CLI::Option* Input(CLI::Option* option) {
  FileOptions().push_back({option, false, {}});
  return option;
}

CLI::Option* Output(CLI::Option* option) {
  FileOptions().push_back({option, true, {}});
  return option;
}

CLI::Option* OutputDirectory(CLI::Option* option, std::vector<std::string> files) {
  FileOptions().push_back({option, true, std::move(files)});
  return option;
}

int RunProgram(int argc, char** argv, const std::string& description, const std::string& version) {
  KeepLargeBuffersInTheHeap();  // `sddt` and the helper programs it runs (`sddt bench`'s fits)
  MakeBlasSingleThreaded();
  // Ctrl-C or a kill during a write leaves no temporary file behind.
  RemoveTemporariesOnSignals();
  CLI::App app{description};
  app.require_subcommand(1);
  app.set_version_flag("--version", version);
  auto& registry = Registry();
  std::sort(registry.begin(), registry.end(),
            [](const CommandEntry& a, const CommandEntry& b) { return a.name < b.name; });
  std::vector<Command> commands;
  for (auto& entry : registry) commands.push_back(entry.setup(app));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }
  try {
    for (auto& command : commands) {
      if (!command.app->parsed()) continue;
      const std::vector<NamedFile> files = DeclaredFiles(command.app);
      if (const std::string why = CheckFiles(files); !why.empty()) {
        std::cerr << "sddt " << command.app->get_name() << ": error: " << why << "\n";
        return kExitUsage;
      }
      const bool to_stdout = std::any_of(files.begin(), files.end(), [](const NamedFile& f) {
        return f.output && IsStandardOutput(f.path);
      });
      const StdoutToStderr redirect(to_stdout);
      return command.run();
    }
  } catch (const sddt::InadmissibleSketch& e) {
    std::cerr << "sddt: error: " << e.what() << "\n";
    return kExitInadmissible;
  } catch (const sddt::Error& e) {
    std::cerr << "sddt: error: " << e.what() << "\n";
    return kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "sddt: internal error: " << e.what() << "\n";
    return kExitFailure;
  }
  return kExitUsage;
}

}  // namespace sddt::cli
