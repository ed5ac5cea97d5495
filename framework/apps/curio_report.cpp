// SPDX-License-Identifier: MIT
// curio-report: redraws the tables, plots and HTML page of a results directory from its
// files alone.
#include <cstdio>
#include <filesystem>
#include <system_error>

#include <CLI/CLI.hpp>

#include <curio/engine/config/tool.hpp>
#include <curio/engine/files/output_dir.hpp>
#include <curio/engine/results/report.hpp>

int main(int argc, char** argv) {
  CLI::App app{
      "curio-report: redraws table.md, table.tex, the recall and recognition plots "
      "(PNG and SVG) and report.html of a curio results directory from its files "
      "(manifest.json, summary.json, fold CSVs), without re-running anything.\n"
      "Example: curio-report results/table1",
      "curio-report"};
  std::string dir;
  bool no_plots = false, recompute = false;
  std::vector<std::string> merge;
  app.add_option("results", dir,
                 "a results directory written by curio-run (with --merge: the "
                 "new directory to write)")
      ->required();
  app.add_flag("--no-plots", no_plots, "tables and HTML only");
  app.add_flag("--recompute", recompute,
               "re-summarise summary.json from the fold files first (each fold must be whole)");
  app.add_option("--merge", merge,
                 "join these shard directories (curio-run --shard I/N, one configuration) "
                 "into RESULTS, which must be new or empty")
      ->expected(1, -1);
  app.set_version_flag("--version", curio::version_line("curio-report"));
  if (const int code = curio::parse_command_line(app, "curio-report", argc, argv); code >= 0)
    return code;
  return curio::run_tool("curio-report", [&] {
    curio::setup_logging("warn");
    const curio::ReportOptions options{true, !no_plots, recompute};
    if (merge.empty()) {
      std::error_code ec;
      if (!std::filesystem::exists(dir, ec))
        throw curio::Error("'" + dir +
                           "' does not exist (name a results directory written by "
                           "curio-run, e.g. results/quick)");
      // Its files are half-written while a run holds it.
      if (const std::string writer = curio::directory_writer(dir); !writer.empty())
        throw curio::Error("'" + dir + "' is being written by " + writer +
                           "; run curio-report once it has finished");
    }
    const auto files = merge.empty() ? curio::write_report(dir, options)
                                     : curio::merge_shards(dir, merge, options);
    for (const auto& f : files) std::printf("%s\n", f.c_str());
    return 0;
  });
}
