// `sddt bench` and `sddt bench-merge` end to end on a tiny temporary dataset: the exact CSV
// header, the Markdown summary, sharding + merging = the unsharded run, and the bad-input exits.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <tuple>

#include <gtest/gtest.h>

#include "sddt/sketch.hpp"
#include "testing/cli.hpp"
#include "testing/shapes.hpp"

namespace sddt {
namespace {

namespace fs = std::filesystem;

constexpr const char* kHeader =
    "shape,solver,seed,status,time,iterations,H,H_normalised,contact_H,H_abs,contact_H_abs,"
    "contact_points,eval_time,params,oas,message,length_ratio,max_condition,verdict";

using Result = testing::CliResult;

class BenchCli : public testing::CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    fs::create_directories(dir_ / "data");
    // The real manifest's columns; two small shapes in pixel-like units.
    std::ofstream manifest(dir_ / "data" / "manifest.csv");
    manifest << "name,set,icon,licence,role,points,bbox_diagonal,morphology\n"
             << "blob,test,none,CC0,extra,120,0,none\n"
             << "egg,test,none,CC0,extra,150,0,none\n";
    WriteSketchCsv(testing::Transformed(testing::RoundedSquare(1.0, 0.6, 120), 50.0, {200, 150}),
                   (dir_ / "data" / "blob.csv").string());
    WriteSketchCsv(testing::Ellipse(80.0, 50.0, 150, 0.0, {300.0, 250.0}),
                   (dir_ / "data" / "egg.csv").string());
  }
  static std::string Read(const std::string& path) { return testing::ReadFile(path); }
  static std::vector<std::string> Lines(const std::string& path) {
    std::ifstream in(path);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
  }
  // (shape, solver, seed) of every row.
  static std::set<std::tuple<std::string, std::string, std::string>> Keys(const std::string& path) {
    std::set<std::tuple<std::string, std::string, std::string>> keys;
    const auto lines = Lines(path);
    for (std::size_t i = 1; i < lines.size(); ++i) {
      std::stringstream s(lines[i]);
      std::string a, b, c;
      std::getline(s, a, ',');
      std::getline(s, b, ',');
      std::getline(s, c, ',');
      keys.emplace(a, b, c);
    }
    return keys;
  }

  std::string Data() const { return "'" + Path("data") + "'"; }
};

// Without a manifest, every outline file of the folder is a shape named by its file name (CSV
// and JSON, in file-name order; other files ignored), and the refusals name the folder.
TEST_F(BenchCli, APlainFolderOfOutlinesNeedsNoManifest) {
  fs::remove(dir_ / "data" / "manifest.csv");
  {
    std::ofstream json(dir_ / "data" / "ring.json");
    json << "{\"points\": [";
    const Eigen::Matrix2Xd ring = testing::Ellipse(40.0, 40.0, 90, 0.0, {0.0, 0.0});
    for (Eigen::Index k = 0; k < ring.cols(); ++k)
      json << (k ? ", " : "") << "[" << ring(0, k) << ", " << ring(1, k) << "]";
    json << "]}\n";
    std::ofstream notes(dir_ / "data" / "README.txt");
    notes << "not an outline\n";
  }
  Result r = Run("bench " + Data() + " --solvers lbfgs-smooth --max-time 2 --jobs 2 -q -o '" +
                 Path("r.csv") + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto lines = Lines(Path("r.csv"));
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[1].rfind("blob,lbfgs-smooth,0,", 0), 0u) << lines[1];
  EXPECT_EQ(lines[2].rfind("egg,lbfgs-smooth,0,", 0), 0u) << lines[2];
  EXPECT_EQ(lines[3].rfind("ring,lbfgs-smooth,0,", 0), 0u) << lines[3];
  r = Run("bench " + Data() + " --solvers lbfgs-smooth --shapes unicorn -o '" + Path("z.csv") + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("'unicorn' is not in"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no manifest"), std::string::npos) << r.err;
  fs::create_directories(dir_ / "empty");
  r = Run("bench '" + Path("empty") + "' --solvers lbfgs-smooth -o '" + Path("z.csv") + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no manifest.csv and no outline files"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(Path("z.csv")));
}

TEST_F(BenchCli, WritesTheCsvWithTheExactHeaderAndASummary) {
  const Result r = Run("bench " + Data() + " --solvers lbfgs-smooth --max-time 2 --jobs 2 -o '" +
                       Path("r.csv") + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto lines = Lines(Path("r.csv"));
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], kHeader);
  EXPECT_EQ(lines[1].rfind("blob,lbfgs-smooth,0,", 0), 0u) << lines[1];
  EXPECT_EQ(lines[2].rfind("egg,lbfgs-smooth,0,", 0), 0u) << lines[2];
  // Progress names the run and its count.
  EXPECT_NE(r.err.find("/2] "), std::string::npos) << r.err;
  const std::string md = Read(Path("r.md"));
  EXPECT_NE(md.find("| lbfgs-smooth |"), std::string::npos) << md;
  EXPECT_NE(md.find("median H"), std::string::npos);
  EXPECT_FALSE(fs::exists(Path("r.csv.tmp." + std::to_string(::getpid()))));
}

// --models keeps every fitted model (it evaluates to the row's H); --no-contact leaves the contact
// columns at -1 and the rest of the row as without it.
TEST_F(BenchCli, SavesModelsAndSkipsContactOnRequest) {
  const Result r = Run("bench " + Data() + " --solvers lbfgs-smooth --shapes egg --max-time 2 -q " +
                       "--no-contact --models '" + Path("models") + "' -o '" + Path("r.csv") + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto lines = Lines(Path("r.csv"));
  ASSERT_EQ(lines.size(), 2u);
  std::vector<std::string> cells;
  std::stringstream row(lines[1]);
  for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
  ASSERT_GE(cells.size(), 12u);
  EXPECT_EQ(cells[8], "-1");   // contact_H
  EXPECT_EQ(cells[11], "-1");  // contact_points
  const std::string model = Path("models/egg.lbfgs-smooth.0.model.json");
  ASSERT_TRUE(fs::exists(model));
  const Result e = Run("eval '" + model + "' '" + Path("data/egg.csv") + "' --json");
  ASSERT_EQ(e.code, 0) << e.err;
  const double h_row = std::stod(cells[9]);
  const auto at = e.out.find("\"hausdorff\":");
  ASSERT_NE(at, std::string::npos) << e.out;
  EXPECT_NEAR(std::stod(e.out.substr(at + 12)), h_row, 1e-4 * h_row + 1e-9);
}

TEST_F(BenchCli, ShardsMergeToTheUnshardedRun) {
  const std::string common = " --solvers lbfgs-smooth --max-time 1 --repeat 2 --shapes egg -q ";
  ASSERT_EQ(Run("bench " + Data() + common + "-o '" + Path("all.csv") + "'").code, 0);
  ASSERT_EQ(Run("bench " + Data() + common + "--shard 1/2 -o '" + Path("s1.csv") + "'").code, 0);
  ASSERT_EQ(Run("bench " + Data() + common + "--shard 2/2 -o '" + Path("s2.csv") + "'").code, 0);
  EXPECT_EQ(Lines(Path("s1.csv")).size(), 2u);
  EXPECT_EQ(Lines(Path("s2.csv")).size(), 2u);
  const Result m = Run("bench-merge '" + Path("s2.csv") + "' '" + Path("s1.csv") + "' -o '" +
                       Path("m.csv") + "'");
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(Keys(Path("m.csv")), Keys(Path("all.csv")));
  EXPECT_EQ(Keys(Path("m.csv")).size(), 2u);
  EXPECT_EQ(Lines(Path("m.csv"))[0], kHeader);
  EXPECT_TRUE(fs::exists(Path("m.md")));
  // Merging a shard with itself is an overlap, refused.
  const Result twice = Run("bench-merge '" + Path("s1.csv") + "' '" + Path("s1.csv") + "' -o '" +
                           Path("x.csv") + "'");
  EXPECT_EQ(twice.code, 1);
  EXPECT_NE(twice.err.find("overlapping"), std::string::npos) << twice.err;
  // A file with another header is refused, naming it.
  std::ofstream(Path("bad.csv")) << "shape,solver\nx,y\n";
  const Result bad = Run("bench-merge '" + Path("s1.csv") + "' '" + Path("bad.csv") + "' -o '" +
                         Path("y.csv") + "'");
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("bad.csv"), std::string::npos) << bad.err;
}

// bench-merge keeps every cell as written (quoting included) and only sorts, seeds numerically;
// the summary counts the failed and errored runs.
TEST_F(BenchCli, MergeKeepsCellsAsWrittenAndSortsRuns) {
  const std::string a =
      "egg,lbfgs-smooth,10,CONVERGENCE,1.50,12,0.0100,0.0100,-1,1.6,-1,-1,0.2,4128,yes,,1.01,"
      "12.5,good";
  const std::string b = "egg,lbfgs-smooth,2,ERROR,-1,-1,-1,-1,-1,-1,-1,-1,-1,-1,yes,boom,-1,-1,";
  const std::string c =
      "\"a,b\",base-system,0,CONVERGENCE,0.5,537,0.0370492,0.0370492,0.0370492,19.3921,19.3921,"
      "53823,0.70289,3,yes,\"say \"\"hi\"\", twice\",1.2,1,poor";
  std::ofstream(Path("one.csv")) << kHeader << "\n" << a << "\n" << c << "\n";
  std::ofstream(Path("two.csv")) << kHeader << "\r\n" << b << "\r\n";
  const Result m = Run("bench-merge '" + Path("one.csv") + "' '" + Path("two.csv") + "' -o '" +
                       Path("m.csv") + "'");
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(Read(Path("m.csv")), std::string(kHeader) + "\n" + c + "\n" + b + "\n" + a + "\n");
  const std::string md = Read(Path("m.md"));
  EXPECT_NE(md.find("| lbfgs-smooth | yes | 2 | 1 | 0.01 |"), std::string::npos) << md;
  EXPECT_NE(md.find("1 runs ended with an error"), std::string::npos) << md;
  EXPECT_NE(md.find("| 1 / 1 |"), std::string::npos) << "good verdicts of lbfgs-smooth\n" << md;
}

// A results file from before the verdict columns were appended still merges: its runs get the
// new header with those cells unknown.
TEST_F(BenchCli, MergeReadsFilesWrittenBeforeTheVerdictColumns) {
  const std::string header = kHeader;
  const std::string old_header = header.substr(0, header.find(",length_ratio"));
  const std::string run = "egg,lbfgs-smooth,0,CONVERGENCE,1.5,12,0.01,0.01,-1,1.6,-1,-1,0.2,4128,yes,";
  std::ofstream(Path("old.csv")) << old_header << "\n" << run << "\n";
  const Result m = Run("bench-merge '" + Path("old.csv") + "' -o '" + Path("m.csv") + "'");
  ASSERT_EQ(m.code, 0) << m.err;
  EXPECT_EQ(Read(Path("m.csv")), header + "\n" + run + ",-1,-1,\n");
}

TEST_F(BenchCli, BaselinesAddTheirRows) {
  const Result r = Run("bench " + Data() + " --baselines --shapes egg --max-time 2 -q -o '" +
                       Path("b.csv") + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto keys = Keys(Path("b.csv"));
  EXPECT_EQ(keys.count({"egg", "base-system", "0"}), 1u);
  EXPECT_EQ(keys.count({"egg", "neural-ode", "0"}), 1u);
  const auto lines = Lines(Path("b.csv"));
  // The base system around the best circle of an 80 x 50 ellipse: H = 15 / diagonal in both
  // evaluations (the contact points trace the same circle).
  for (const auto& line : lines) {
    if (line.rfind("egg,base-system", 0) != 0) continue;
    std::stringstream s(line);
    std::vector<std::string> f;
    for (std::string x; std::getline(s, x, ',');) f.push_back(x);
    const double diagonal = std::sqrt(160.0 * 160.0 + 100.0 * 100.0);
    EXPECT_NEAR(std::stod(f[7]), 15.0 / diagonal, 1e-3) << line;
    EXPECT_NEAR(std::stod(f[8]), 15.0 / diagonal, 2e-3) << line;
    EXPECT_EQ(f[14], "yes");
  }
}

TEST_F(BenchCli, BadInputExitsWithAMessage) {
  const std::string out = " -o '" + Path("z.csv") + "'";
  Result r = Run("bench " + Data() + " --solvers lbfgs-smooth --shard 3/2" + out);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("'3/2'"), std::string::npos) << r.err;
  r = Run("bench " + Data() + " --solvers lbfgs-smooth --shard abc" + out);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("'abc'"), std::string::npos) << r.err;
  r = Run("bench " + Data() + " --solvers simplex" + out);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("simplex"), std::string::npos) << r.err;
  r = Run("bench '" + Path("nowhere") + "' --solvers lbfgs-smooth" + out);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("manifest.csv"), std::string::npos) << r.err;
  // The manifest and a results file go through the one bounded reader: a directory is named.
  fs::create_directories(Path("odd") + "/manifest.csv");
  r = Run("bench '" + Path("odd") + "' --solvers lbfgs-smooth" + out);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("manifest.csv: is a directory, not a table file"), std::string::npos)
      << r.err;
  r = Run("bench " + Data() + " --solvers lbfgs-smooth --shapes unicorn" + out);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("unicorn"), std::string::npos) << r.err;
  r = Run("bench " + Data() + " --solvers lbfgs-smooth --jobs 0" + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(Path("z.csv")));
}

}  // namespace
}  // namespace sddt
