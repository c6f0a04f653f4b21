// sddt bench-merge a.csv b.csv ... -o all.csv: joins the CSVs of sharded `sddt bench` runs
// (refusing another header or a run in two files), sorts the rows and rewrites the summary.
#include <iostream>
#include <memory>

#include "command.hpp"
#include "helper_programs.hpp"
#include "results.hpp"

namespace sddt::bench {
namespace {

cli::Command SetupBenchMerge(CLI::App& app) {
  struct Options {
    std::vector<std::string> inputs;
    std::string output;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("bench-merge", cli::HelperDescription("bench-merge"));
  cli::Input(sub->add_option("INPUTS", o->inputs, "Shard CSVs written by sddt bench")->required());
  cli::Output(
      sub->add_option("-o,--output", o->output, "Merged CSV (the summary goes next to it as .md)")
          ->required());
  return {sub, [o]() {
            const std::vector<ResultRow> rows = MergeResults(o->inputs);
            WriteResults(rows, o->output,
                         "sddt bench (merged from " + std::to_string(o->inputs.size()) + " files)");
            std::cerr << "sddt bench-merge: " << rows.size() << " runs; wrote " << o->output
                      << " and " << MarkdownPath(o->output) << "\n";
            return static_cast<int>(cli::kExitOk);
          }};
}

}  // namespace
}  // namespace sddt::bench

SDDT_REGISTER_COMMAND(bench_merge, sddt::bench::SetupBenchMerge);
