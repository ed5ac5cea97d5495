// SPDX-License-Identifier: MIT
// curio-run: runs an experiment file end to end and writes its results.
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>

#include <curio/engine/config/experiment.hpp>
#include <curio/engine/config/tool.hpp>
#include <curio/engine/host/plugin_host.hpp>
#include <curio/engine/host/plugin_loader.hpp>
#include <curio/engine/host/unit_guard.hpp>
#include <curio/engine/run/evaluation.hpp>
#include <curio/engine/sweep/sweep.hpp>
#include <curio/version.hpp>

#include "mpi/mpi_group.hpp"

namespace {

void list_plugins(bool verbose) {
  const curio::PluginRegistry registry(curio::PluginRegistry::default_directories());
  std::printf("search path:\n");
  for (const auto& d : registry.directories()) std::printf("  %s\n", d.c_str());
  std::printf("\n%-8s %-18s %-8s %-4s %s\n", "kind", "name", "version", "abi", "file");
  for (const auto& p : registry.plugins()) {
    std::printf("%-8s %-18s %-8s %-4u %s\n", curio::plugin_kind_name(p.kind), p.name.c_str(),
                p.version.c_str(), p.abi_version, p.path.c_str());
    if (verbose) {
      std::printf("         %s\n", p.summary.c_str());
      std::vector<curio::ParamSpec> specs;
      try {
        if (p.kind == curio::PluginKind::policy)
          specs = curio::instantiate<curio::Policy>(p)->param_specs();
        else if (p.kind == curio::PluginKind::oracle)
          specs = curio::instantiate<curio::Oracle>(p)->param_specs();
        else
          specs = curio::instantiate<curio::VisualSystem>(p)->param_specs();
      } catch (const std::exception& e) {
        std::printf("         (cannot list parameters: %s)\n", e.what());
      }
      for (const auto& s : specs)
        std::printf("         params.%s (%s, default %s)%s: %s\n", s.name.c_str(),
                    curio::param_type_name(s.type), s.default_value.c_str(),
                    s.required ? " required" : "", s.doc.c_str());
    }
  }
  if (!registry.rejected().empty()) {
    std::printf("\nrefused:\n");
    for (const auto& r : registry.rejected())
      std::printf("  %s\n    %s\n", r.path.c_str(), r.reason.c_str());
  }
}

/// --shard I/N: every N-th fold starting at I.
void set_shard(const std::string& shard, curio::RunOptions& options) {
  int i = -1, n = -1;
  char tail = 0;
  if (std::sscanf(shard.c_str(), "%d/%d%c", &i, &n, &tail) != 2 || n < 1 || i < 0 || i >= n)
    throw curio::Error("--shard '" + shard + "': expected I/N with 0 <= I < N (e.g. 0/4)");
  options.shard_index = i;
  options.shard_count = n;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "curio-run: runs a curio experiment (policies x datasets x folds) and writes "
      "results/<experiment>/: per-fold CSVs, summary.json, tables and a manifest.\n"
      "Example: curio-run experiments/table1.yaml --set protocol.folds=2",
      "curio-run"};
  std::string file;
  std::vector<std::string> sets;
  int threads = -1;
  bool list = false, verbose = false, print_keys = false, quiet = false, version = false;
  bool resume = false, force = false;
  std::string shard;
  std::string log_level = "info";
  app.add_option("experiment", file, "experiment YAML file (see experiments/KEYS.md)");
  app.add_option("--set", sets, "override a key: --set protocol.folds=2 (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--threads", threads, "worker threads (0: one per core; default: the file's)");
  app.add_flag("--resume", resume,
               "skip the folds already in the results directory (same configuration and code "
               "only; safe after an interruption, even kill -9)");
  app.add_flag("--force", force,
               "replace an earlier curio results directory (with --resume: only when it "
               "cannot be resumed)");
  app.add_option("--shard", shard,
                 "I/N: run every N-th fold starting at I (0 <= I < N), for another machine; "
                 "join the shards with curio-report --merge");
  app.add_flag("--list-plugins", list, "list the plug-ins found, and why any were refused");
  app.add_flag("--verbose", verbose, "with --list-plugins: summaries and parameters");
  app.add_flag("--print-keys", print_keys, "print the experiment-file keys (KEYS.md) and exit");
  app.add_flag("--quiet", quiet, "no progress lines");
  app.add_option("--log-level", log_level, "debug, info, warn or error")
      ->check(CLI::IsMember({"debug", "info", "warn", "error"}));
  app.add_flag("--version", version, "print the version and exit");
  if (const int code = curio::parse_command_line(app, "curio-run", argc, argv); code >= 0)
    return code;

  // A run's plug-ins play in a child process watched by this one, which reports a plug-in
  // that ends the process where no hook can see it (_exit, SIGKILL): still before any thread.
  if (!version && !list && !print_keys) curio::supervise_units();
  curio::exit_on_interrupt("curio-run");
  return curio::run_tool("curio-run", [&]() -> int {
    curio::setup_logging(quiet ? "warn" : log_level);
    if (version) {
      const char* mpi = curio::kBuiltWithMpi ? ", MPI" : "";
      std::printf("curio-run %s (plug-in ABI %u%s)\n", CURIO_VERSION_STRING,
                  CURIO_PLUGIN_ABI_VERSION, mpi);
      return 0;
    }
    if (print_keys) {
      std::cout << curio::experiment_keys_markdown();
      return 0;
    }
    if (list) {
      list_plugins(verbose);
      return 0;
    }
    if (file.empty()) throw CLI::RequiredError("experiment");
    const curio::Experiment e = curio::load_experiment(file, sets);
    curio::RunOptions options;
    options.threads = threads;
    options.progress = !quiet;
    options.resume = resume;
    options.force = force;
    if (!shard.empty()) set_shard(shard, options);
    const std::unique_ptr<curio::ProcessGroup> world = curio::launched_group(&argc, &argv);
    options.group = world.get();
    const int failed =
        e.sweep.present ? curio::run_sweep(file, sets, options) : curio::run_experiment(e, options);
    if (failed > 0) {
      std::fprintf(stderr, "curio-run: %d fold(s) failed; see the .error files under %s/%s\n",
                   failed, e.output_dir.c_str(), e.name.c_str());
      return curio::kExitRunFailed;
    }
    return 0;
  });
}
