// SPDX-License-Identifier: MIT
// curio-bench: times curio's compute-heavy workloads and prints one JSON object per line, with
// the workload definitions and field names of the PyTorch reference (docs/performance.md says
// how to run both side by side):
//   A  the policy's forward pass per dialog round (the learned plug-in's choose()), plus the
//      stub environment's step;
//   B  one advantage actor-critic update over a T-round dialog, per round;
//   C  50 full-batch Adam steps of the visual system's four attribute heads;
//   D  the Entropy baseline's bookkeeping, the reference's workload: its choose() on a round
//      state and f_o's update of the memory, nothing else, rounds/s;
//   R  (only when named) the engine's whole round with the Entropy baseline: choose(), the
//      composed question, the stub Oracle's reply, f_o and observe(), rounds/s;
//   P  (only when named) a Python policy's cost per round beside the C++ Entropy plug-in,
//      and a constant Python policy's: the cost of crossing into Python (docs/python.md).
// A, B, D and R run the real plug-ins, loaded with dlopen as curio-run loads them; A, B and R
// in the engine's own dialog (EpisodeDialog), so what is timed is what an experiment runs.
// One diagnostic is not a timing: S measures how alike the paper network's graph
// convolutions make the objects (over-smoothing), untrained or for a --checkpoint.
// This file is its command line; the parts are in apps/bench/ (bench_tool.hpp).
#include <cstdio>

#include <CLI/CLI.hpp>

#include <curio/engine/config/tool.hpp>

#include "bench_tool.hpp"

namespace {

using namespace curio_bench;

/// The command line's options, into `o`.
void add_options(CLI::App& app, Options& o) {
  app.add_option("--bench", o.benches,
                 "workloads to run (A B C D; R, the engine's whole round, S, the "
                 "over-smoothing diagnostic, and P, a Python policy beside the C++ Entropy "
                 "plug-in, only when named)")
      ->check(CLI::IsMember({"A", "B", "C", "D", "R", "S", "P"}));
  app.add_option("--python-policy", o.python_policy,
                 "P: the Python policy, FILE:CLASS (the python plug-in's file and class)")
      ->capture_default_str();
  app.add_option("--checkpoint", o.checkpoints,
                 "S: paper-network checkpoints to measure besides the untrained networks")
      ->check(CLI::ExistingFile);
  app.add_option("--data", o.data,
                 "S: play real dialogs on this dataset's first --S-images images (e.g. the "
                 "Standard val split) instead of stub images")
      ->check(CLI::ExistingDirectory);
  app.add_option("--vision", o.vision, "S with --data: the visual system plug-in")
      ->capture_default_str();
  app.add_option("--vision-param", o.vision_params, "S with --data: a vision parameter key=value");
  app.add_option("--S-images", o.s_images, "S with --data: images played (one episode)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--threads", o.threads,
                 "thread counts to report; curio's kernels run on one thread each (curio-run "
                 "and curio-train parallelise across folds and episodes), so only 1 is timed")
      ->check(CLI::PositiveNumber);
  app.add_option("--K", o.ks, "objects per image (A, B, D, R, P, S)")->check(CLI::Range(1, 64));
  app.add_option("--arch", o.architectures, "policy networks for A and B (paper curio)")
      ->check(CLI::IsMember({"paper", "curio"}));
  app.add_option("--T", o.rounds, "dialog rounds")->check(CLI::Range(1, 10000));
  app.add_option("--episodes-A", o.episodes_a, "timed dialogs of A")->check(CLI::PositiveNumber);
  app.add_option("--episodes-B", o.episodes_b, "timed updates of B")->check(CLI::PositiveNumber);
  app.add_option("--N", o.ns, "labelled objects for C")->check(CLI::Range(1, 1000000));
  app.add_option("--D", o.d, "feature width for C")->check(CLI::Range(1, 100000));
  app.add_option("--H", o.h, "hidden width for C")->check(CLI::Range(1, 100000));
  app.add_option("--steps", o.steps, "Adam steps per repetition of C")->check(CLI::PositiveNumber);
  app.add_option("--reps-C", o.reps_c, "timed repetitions of C")->check(CLI::PositiveNumber);
  app.add_option("--rounds-D", o.rounds_d, "rounds per repetition of D")
      ->check(CLI::PositiveNumber);
  app.add_option("--reps-D", o.reps_d, "timed repetitions of D")->check(CLI::PositiveNumber);
  app.add_option("--max-other", o.max_other,
                 "rerun a benchmark (after 10 s) while other processes used more cores than this");
  app.add_option("--tries", o.tries, "most runs of one benchmark")->check(CLI::PositiveNumber);
  app.add_flag("--quick", o.quick, "a smoke test: few repetitions");
}

/// Every benchmark `o` names, one JSON line each, after the machine's line.
void run_benches(const Options& o) {
  curio::setup_logging("warn");
  const auto emit = [](const json& j) {
    std::printf("%s\n", j.dump().c_str());
    std::fflush(stdout);
  };
  emit(env_line(o));
  const Plugins plugins;
  const auto wants = [&](const char* b) {
    return std::find(o.benches.begin(), o.benches.end(), b) != o.benches.end();
  };
  for (const int threads : o.threads) {
    if (threads != 1) {
      emit({{"bench", "note"},
            {"threads", threads},
            {"text", "not timed: curio's kernels are single-threaded"}});
      continue;
    }
    const auto tagged = [&](json j) {
      json out = {{"bench", j["bench"]}, {"threads", 1}};
      for (auto it = j.begin(); it != j.end(); ++it)
        if (it.key() != "bench") out[it.key()] = it.value();
      return out;
    };
    for (const int k : o.ks)
      for (const std::string& arch : o.architectures) {
        if (wants("A")) emit(tagged(measured(o, [&] { return bench_a(o, plugins, arch, k); })));
        if (wants("B")) emit(tagged(measured(o, [&] { return bench_b(o, plugins, arch, k); })));
      }
    if (wants("C"))
      for (const int n : o.ns)
        for (const bool f : {false, true})
          emit(tagged(measured(o, [&] { return bench_c(o, n, f); })));
    if (wants("D"))
      for (const int k : o.ks) emit(tagged(measured(o, [&] { return bench_d(o, plugins, k); })));
    if (wants("R"))
      for (const int k : o.ks) emit(tagged(measured(o, [&] { return bench_r(o, plugins, k); })));
    if (wants("P"))
      for (const int k : o.ks) emit(tagged(measured(o, [&] { return bench_p(o, plugins, k); })));
    if (wants("S"))
      for (const int k : o.ks) {
        emit(tagged(bench_s(o, plugins, "", false, k)));
        emit(tagged(bench_s(o, plugins, "", true, k)));
        for (const std::string& ckpt : o.checkpoints)
          emit(tagged(bench_s(o, plugins, ckpt, false, k)));
      }
  }
}

}  // namespace

int main(int argc, char** argv) {
  return curio::run_tool("curio-bench", [&] {
    Options o;
    CLI::App app{
        "curio-bench: times curio's compute-heavy workloads (A policy forward per round, B A2C "
        "update per round, C 50 Adam steps of the attribute heads, D Entropy bookkeeping) and "
        "prints one JSON object per line, in the PyTorch reference's field names "
        "(docs/performance.md).",
        "curio-bench"};
    app.footer("Example: curio-bench --bench A B --K 7 --quick");
    add_options(app, o);
    app.set_version_flag("--version", curio::version_line("curio-bench"));
    // The whole benchmark takes minutes: it runs only when asked for by some option.
    if (argc <= 1) {
      std::printf("%s", app.help().c_str());
      return 0;
    }
    if (const int code = curio::parse_command_line(app, "curio-bench", argc, argv); code >= 0)
      return code;
    if (o.quick) {
      o.episodes_a = o.episodes_b = 2;
      o.reps_c = o.reps_d = 1;
      o.rounds_d = 500;
      o.warm = 1;
    }
    run_benches(o);
    return 0;
  });
}
