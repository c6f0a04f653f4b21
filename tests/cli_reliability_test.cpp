// What the `sddt` program does with hostile output paths and option values: temporaries that no
// planted link can redirect and that a signal does not leave behind, FIFOs and standard output
// written in place, an output that is an input refused, and number errors in plain words (the
// number parser's fuzz corpus is replayed here too).
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "fuzz/cli_numbers_body.hpp"
#include "numbers.hpp"
#include "sddt/atomic_file.hpp"
#include "sddt/error.hpp"
#include "testing/cli.hpp"

namespace sddt {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::ReadFile;

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// The names in `dir` (sorted).
std::vector<std::string> Listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

bool HasTemporary(const fs::path& dir) {
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().filename().string().find(".tmp") != std::string::npos) return true;
  }
  return false;
}

class CliReliability : public testing::CliTest {
 protected:
  // A small identity model, the input of cycle and rollout.
  std::string Model() {
    const std::string model = Path("model.json");
    if (!fs::exists(model)) {
      const CliResult r = Run("init --radius 1 --blocks 1 --width 2 -o '" + model + "'");
      EXPECT_EQ(r.code, 0) << r.err;
    }
    return model;
  }
};

// The attack: links at the names an old writer used (OUT.tmp.PID, planted for the very
// pid that writes) to a victim file. The writer's temporaries are exclusive and unpredictable, so
// the victim stays as it was and the links stay links.
TEST_F(CliReliability, LinksPlantedInTheOutputDirectoryAreNotFollowed) {
  const std::string model = Model();
  const std::string victim = Path("victim.txt");
  WriteText(victim, "precious\n");
  const std::string out = Path("out.csv");
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    char go = 0;
    ::close(ready[1]);
    if (::read(ready[0], &go, 1) != 1) ::_exit(99);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, STDOUT_FILENO);
    ::dup2(null, STDERR_FILENO);
    ::execl(SDDT_CLI_PATH, "sddt", "cycle", model.c_str(), "--samples", "16", "-o", out.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(98);
  }
  ::close(ready[0]);
  const std::vector<std::string> planted = {out + ".tmp." + std::to_string(pid), out + ".tmp",
                                            out + "~", out + ".tmp" + std::to_string(pid)};
  for (const std::string& link : planted) fs::create_symlink(victim, link);
  ASSERT_EQ(::write(ready[1], "g", 1), 1);
  ::close(ready[1]);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  EXPECT_EQ(ReadFile(victim), "precious\n");
  for (const std::string& link : planted) EXPECT_TRUE(fs::is_symlink(link)) << link;
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(out)));
  EXPECT_EQ(ReadFile(out).rfind("x,y\n", 0), 0u);
  std::vector<std::string> expected = {"model.json", "out.csv", "stderr.txt", "stdout.txt",
                                       "victim.txt"};
  for (const std::string& link : planted) expected.push_back(fs::path(link).filename());
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(Listing(dir_), expected);
}

// An output path that is itself a link (say, planted in /tmp) is replaced by the new file; the
// link's target is left alone.
TEST_F(CliReliability, AnOutputThatIsALinkIsReplacedNotWrittenThrough) {
  const std::string model = Model();
  const std::string victim = Path("victim.txt");
  WriteText(victim, "precious\n");
  const std::string out = Path("out.csv");
  fs::create_symlink(victim, out);
  const CliResult r = Run("cycle '" + model + "' --samples 8 -o '" + out + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(ReadFile(victim), "precious\n");
  EXPECT_FALSE(fs::is_symlink(out));
  EXPECT_EQ(ReadFile(out).rfind("x,y\n", 0), 0u);
  EXPECT_EQ(Listing(dir_), (std::vector<std::string>{"model.json", "out.csv", "stderr.txt",
                                                     "stdout.txt", "victim.txt"}));
}

// -o onto a FIFO writes into the FIFO; the node stays a FIFO (before: replaced by a regular file).
TEST_F(CliReliability, AFifoOutputIsWrittenInPlace) {
  const std::string model = Model();
  const std::string fifo = Path("out.fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // Our end is open (non-blocking) before sddt runs, so its open for writing does not wait; the
  // few hundred bytes fit in the pipe buffer.
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(reader, 0);
  const CliResult r = Run("cycle '" + model + "' --samples 8 -o '" + fifo + "'");
  std::string received;
  char buffer[4096];
  for (ssize_t n; (n = ::read(reader, buffer, sizeof buffer)) > 0;) received.append(buffer, n);
  ::close(reader);
  ASSERT_EQ(r.code, 0) << r.err;
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_EQ(received.rfind("x,y\n", 0), 0u) << received;
  EXPECT_EQ(std::count(received.begin(), received.end(), '\n'), 9);
  EXPECT_FALSE(HasTemporary(dir_));
}

// `-o -` and `-o /dev/stdout` write the file to standard output, and the subcommand's own
// messages go to stderr so that stdout carries the file alone.
TEST_F(CliReliability, DashAndDevStdoutWriteStandardOutput) {
  const std::string model = Model();
  for (const std::string& name : {std::string("-"), std::string("/dev/stdout")}) {
    const CliResult r = Run("cycle '" + model + "' --samples 4 -o " + name);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.out.rfind("x,y\n", 0), 0u) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 5) << r.out;
    EXPECT_NE(r.err.find("wrote " + name), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(Path("-")));
  }
  // A model to stdout is the model file itself.
  const CliResult r = Run("init --radius 2 --blocks 1 --width 2 -o -");
  ASSERT_EQ(r.code, 0) << r.err;
  WriteText(Path("piped.json"), r.out);
  EXPECT_EQ(Run("info '" + Path("piped.json") + "'").code, 0);
}

// SIGINT or SIGTERM while a large model is being written: the temporary file is removed and the
// process still ends by that signal. The writer is stopped (SIGSTOP) while its temporary exists,
// so the signal is known to arrive mid-write.
TEST_F(CliReliability, ASignalDuringTheWriteLeavesNoTemporary) {
  for (const int signal_number : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(signal_number);
    bool interrupted_mid_write = false;
    for (int attempt = 0; attempt < 5 && !interrupted_mid_write; ++attempt) {
      const fs::path dir = dir_ / ("run" + std::to_string(attempt));
      fs::create_directories(dir);
      const std::string out = (dir / "big.json").string();
      const pid_t pid = ::fork();
      ASSERT_GE(pid, 0);
      if (pid == 0) {
        const int null = ::open("/dev/null", O_WRONLY);
        ::dup2(null, STDOUT_FILENO);
        ::dup2(null, STDERR_FILENO);
        ::execl(SDDT_CLI_PATH, "sddt", "init", "--blocks", "4", "--width", "256", "--depth",
                "4", "-o", out.c_str(), static_cast<char*>(nullptr));
        ::_exit(98);
      }
      int status = 0;
      bool exited = false;
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
      while (!HasTemporary(dir) && std::chrono::steady_clock::now() < deadline) {
        if (::waitpid(pid, &status, WNOHANG) == pid) {
          exited = true;
          break;
        }
      }
      if (!exited) {
        ::kill(pid, SIGSTOP);
        ASSERT_EQ(::waitpid(pid, &status, WUNTRACED), pid);
        if (WIFSTOPPED(status)) {
          interrupted_mid_write = HasTemporary(dir);
          ::kill(pid, signal_number);
          ::kill(pid, SIGCONT);
          ASSERT_EQ(::waitpid(pid, &status, 0), pid);
        }
      }
      if (interrupted_mid_write) {
        EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == signal_number) << status;
        EXPECT_EQ(Listing(dir), std::vector<std::string>{}) << "a temporary was left behind";
      }
      EXPECT_FALSE(HasTemporary(dir));
    }
    EXPECT_TRUE(interrupted_mid_write) << "never caught the writer mid-write in 5 attempts";
  }
}

// `fit x.csv -o x.csv` used to replace the sketch by the model. Any output that is the same file
// as an input (however spelled: ./x, a link, a hard link) or as another output is refused before
// any work, exit 2, the input untouched.
TEST_F(CliReliability, AnOutputThatIsAnInputIsRefused) {
  const std::string sketch = Path("x.csv");
  WriteText(sketch, "x,y\n1,0\n0,1\n-1,0\n0,-1\n");
  const std::string original = ReadFile(sketch);
  fs::create_symlink(sketch, Path("link.csv"));
  fs::create_hard_link(sketch, Path("hard.csv"));
  const std::string model = Model();
  const std::string model_text = ReadFile(model);
  const std::string d = dir_.string();
  struct Case {
    std::string args, output_words, input_words;
  };
  const std::vector<Case> cases = {
      {"fit '" + sketch + "' -o '" + sketch + "'", "--output", "SKETCH"},
      {"fit '" + sketch + "' -o '" + d + "/./x.csv'", "--output", "SKETCH"},
      {"fit '" + sketch + "' -o '" + d + "/link.csv'", "--output", "SKETCH"},
      {"fit '" + sketch + "' -o '" + d + "/hard.csv'", "--output", "SKETCH"},
      {"fit '" + sketch + "' -o '" + Path("m.json") + "' --summary '" + sketch + "'", "--summary",
       "SKETCH"},
      {"cycle '" + model + "' -o '" + model + "'", "--output", "MODEL"},
      {"rollout '" + model + "' --start 1,0,0 --duration 1 -o '" + model + "'", "--output",
       "MODEL"},
      {"plot '" + model + "' --sketch '" + sketch + "' -o '" + sketch + "'", "--output",
       "--sketch"},
      {"extract '" + sketch + "' -o '" + sketch + "'", "--output", "IMAGE"},
      {"init --radius 1 -o '" + model + "'", "", ""},  // no input: overwriting is allowed
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const CliResult r = Run(c.args);
    if (c.output_words.empty()) {
      EXPECT_EQ(r.code, 0) << r.err;
      continue;
    }
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("is the same file as the input"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.output_words), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.input_words), std::string::npos) << r.err;
    EXPECT_EQ(ReadFile(sketch), original);
    EXPECT_TRUE(fs::is_symlink(Path("link.csv")));
  }
  // Two outputs onto one file.
  const CliResult r = Run("fit '" + sketch + "' -o '" + Path("m.json") + "' --summary '" + d +
                          "/../" + dir_.filename().string() + "/m.json'");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("are the same file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Path("m.json")));
}

// Range errors in words with short bounds, "not a number" for what is not one, for every
// subcommand's numeric options.
TEST_F(CliReliability, NumberErrorsSayWhatWasExpected) {
  const std::string model = Model();
  const std::string sketch = Path("x.csv");
  WriteText(sketch, "x,y\n1,0\n0,1\n-1,0\n0,-1\n");
  const std::string fit = "fit '" + sketch + "' -o '" + Path("m.json") + "' ";
  const std::string rollout = "rollout '" + model + "' -o '" + Path("t.csv") + "' ";
  struct Case {
    std::string args, expected;
  };
  const std::vector<Case> cases = {
      {fit + "--samples abc", "--samples: 'abc' is not an integer (expected an integer from 8 to "
                              "100000)"},
      {fit + "--samples 5", "--samples: '5' is out of range (expected an integer from 8 to "
                            "100000)"},
      {fit + "--samples 2.5", "'2.5' is not an integer"},
      {fit + "--regularization -1", "--regularization: '-1' is out of range (expected a "
                                    "non-negative number)"},
      {fit + "--tolerance 0", "--tolerance: '0' is out of range (expected a number from 1e-9 to "
                              "1)"},
      {fit + "--tolerance abc", "--tolerance: 'abc' is not a number"},
      {fit + "--seed -3", "--seed: '-3' is out of range (expected a non-negative integer)"},
      {fit + "--blocks 1e9", "--blocks: '1e9' is out of range (expected an integer from 1 to 256)"},
      {"info '" + model + "' --tolerance 0", "--tolerance: '0' is out of range (expected a "
                                              "positive number)"},
      {"info '" + model + "' --tolerance inf", "'inf' is not a finite number"},
      {rollout + "--start 1,0,0 --duration abc", "--duration: 'abc' is not a number (expected a "
                                                 "positive number)"},
      {rollout + "--start 1,0,0 --duration 1 --dt 0", "--dt: '0' is out of range"},
      {rollout + "--start 1,0,zero --duration 1", "z: 'zero' is not a number"},
      {"cycle '" + model + "' --samples 0 -o '" + Path("c.csv") + "'",
       "--samples: '0' is out of range (expected an integer from 1 to 100000000)"},
      {"init --radius -1 -o '" + Path("i.json") + "'", "--radius: '-1' is out of range (expected "
                                                       "a positive number)"},
      {"init --centre 1,nan -o '" + Path("i.json") + "'", "'nan' is not a finite number"},
      {"init --width 0 -o '" + Path("i.json") + "'", "--width: '0' is out of range"},
      {"validate '" + sketch + "' --max-gap 2", "--max-gap: '2' is out of range (expected a "
                                                "number from 0 to 0.999)"},
      {"extract '" + sketch + "' -o '" + Path("e.csv") + "' --threshold 256",
       "--threshold: '256' is out of range (expected an integer from 0 to 255)"},
      {"plot '" + model + "' -o '" + Path("p.png") + "' --width 10",
       "--width: '10' is out of range (expected an integer from 200 to 20000)"},
      {"gallery '" + model + "' '" + sketch + "' -o '" + Path("g.png") + "' --columns x",
       "--columns: 'x' is not an integer"},
      {"overlay '" + model + "' --scene s.json -o '" + Path("o.png") + "' --rollout-periods -2",
       "--rollout-periods: '-2' is out of range (expected a non-negative number)"},
  };
  const std::regex long_number("[0-9]{25,}");
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const CliResult r = Run(c.args);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("not in range"), std::string::npos) << r.err;
    EXPECT_FALSE(std::regex_search(r.err, long_number)) << r.err;
  }
  EXPECT_FALSE(fs::exists(Path("m.json")));
  // An exactly integral real and surrounding spaces are taken: ' 1e1 ' is 10 samples.
  const CliResult ok = Run("cycle '" + model + "' --samples ' 1e1 ' -o '" + Path("c.csv") + "'");
  ASSERT_EQ(ok.code, 0) << ok.err;
  const std::string csv = ReadFile(Path("c.csv"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 11);
}

// A dopri5 rollout that diverges does not advise --method dopri5.
TEST_F(CliReliability, DivergedRolloutAdviceFitsTheMethod) {
  const std::string model = Model();
  const std::string common =
      "rollout '" + model + "' --start 1000,0,0 --duration 1 --dt 0.5 -o '" + Path("t.csv") + "'";
  const CliResult rk4 = Run(common + " --method rk4");
  // (The default, exact, converges from there: no advice needed.)
  EXPECT_EQ(Run(common).code, 0);
  fs::remove(Path("t.csv"));
  EXPECT_EQ(rk4.code, 1);
  EXPECT_NE(rk4.err.find("--method dopri5"), std::string::npos) << rk4.err;
  const CliResult dopri5 = Run(common + " --method dopri5");
  EXPECT_EQ(dopri5.code, 1);
  EXPECT_EQ(dopri5.err.find("try a smaller --dt or --method dopri5"), std::string::npos)
      << dopri5.err;
  EXPECT_NE(dopri5.err.find("dopri5"), std::string::npos) << dopri5.err;
  EXPECT_FALSE(fs::exists(Path("t.csv")));
}

// The writer itself: permissions kept, what cannot be an output refused, nothing left behind.
TEST(AtomicFile, KeepsModesRefusesDirectoriesAndLeavesNoTemporary) {
  const fs::path dir = fs::temp_directory_path() / ("sddt_atomic_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string file = (dir / "a.txt").string();
  WriteFileAtomically(file, "one");
  EXPECT_EQ(ReadFile(file), "one");
  ::chmod(file.c_str(), 0640);
  WriteFileAtomically(file, "two");
  EXPECT_EQ(ReadFile(file), "two");
  struct stat st {};
  ASSERT_EQ(::stat(file.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);
  EXPECT_THROW(WriteFileAtomically(dir.string(), "x"), InputError);
  EXPECT_THROW(WriteFileAtomically((dir / "missing" / "b.txt").string(), "x"), InputError);
  try {
    WriteFileAtomically(dir.string(), "x");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a directory"), std::string::npos) << e.what();
  }
  EXPECT_EQ(Listing(dir), std::vector<std::string>{"a.txt"});
  fs::remove_all(dir);
}

TEST(CliNumbers, ParsesAndDescribes) {
  using cli::NumberSpec;
  std::string canonical;
  double value = 0.0;
  EXPECT_EQ(cli::ParseNumber("1e5", NumberSpec::Integer(8, 100000), &canonical, &value), "");
  EXPECT_EQ(canonical, "100000");
  EXPECT_EQ(cli::ParseNumber("010", NumberSpec::Integer(0, 100), &canonical), "");
  EXPECT_EQ(canonical, "10");  // decimal, not octal
  EXPECT_EQ(cli::ParseNumber("18446744073709551615", NumberSpec::Integer(0, UINT64_MAX),
                             &canonical),
            "");
  EXPECT_EQ(canonical, "18446744073709551615");
  EXPECT_NE(cli::ParseNumber("0x10", NumberSpec::Integer(0, 100), &canonical), "");
  EXPECT_EQ(cli::ParseNumber("1e-310", NumberSpec::Positive(), &canonical, &value), "");
  EXPECT_GT(value, 0.0);
  EXPECT_EQ(cli::ParseNumber("1e999", NumberSpec::Positive(), &canonical),
            "'1e999' is out of range (expected a positive number)");
  EXPECT_EQ(cli::ParseNumber("", NumberSpec::Positive(), &canonical),
            "an empty value is not a number (expected a positive number)");
  EXPECT_EQ(cli::FormatNumber(1e-9), "1e-9");
  EXPECT_EQ(cli::FormatNumber(std::numeric_limits<double>::max()), "1.7976931348623157e308");
  EXPECT_EQ(cli::DescribeNumber(NumberSpec::Real(1e-9, 180.0)), "a number from 1e-9 to 180");
  EXPECT_EQ(cli::DescribeNumber(NumberSpec::Integer(1, UINT64_MAX)), "a positive integer");
  const std::string long_text(5000, '7');
  const std::string message = cli::ParseNumber(long_text, NumberSpec::Integer(0, 9), &canonical);
  EXPECT_LT(message.size(), 120u) << message;
}

// Every corpus file and kept crash of fuzz_cli_numbers, through the fuzz body.
TEST(FuzzCorpus, CliNumbersReplaysWithoutCrashing) {
  const fs::path fuzz = fs::path(SDDT_SOURCE_DIR) / "tests" / "fuzz";
  int replayed = 0;
  for (const char* top : {"corpus", "regressions"}) {
    const fs::path dir = fuzz / top / "cli_numbers";
    if (!fs::is_directory(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string bytes = ReadFile(entry.path().string());
      SCOPED_TRACE(entry.path().string());
      fuzz::FuzzCliNumbers(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      ++replayed;
    }
  }
  EXPECT_GE(replayed, 10);
}

}  // namespace
}  // namespace sddt
