// SPDX-License-Identifier: MIT
// curio-train: trains a learning question policy (the paper's Algorithm 2).
#include <cstdio>

#include <CLI/CLI.hpp>

#include <curio/engine/config/experiment.hpp>
#include <curio/engine/config/tool.hpp>
#include <curio/engine/sweep/sweep.hpp>
#include <curio/engine/training/trainer.hpp>

#include "mpi/mpi_group.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "curio-train: trains the policy named by the experiment's `policy_training:` section over "
      "episodes of images (visual system reset each episode, A2C update after each), "
      "validates it, and writes the best checkpoint. The training state is saved "
      "after every batch; --resume continues a killed run exactly. Under mpirun the "
      "episodes of each batch (policy_training.batch_episodes) are spread over the ranks.\n"
      "Example: curio-train experiments/train_learned.yaml --set policy_training.episodes=20",
      "curio-train"};
  std::string file;
  std::vector<std::string> sets;
  bool resume = false, force = false, allow_dirty = false, quiet = false;
  int stop_after = -1;
  int threads = -1;
  app.add_option("experiment", file, "experiment YAML with a policy_training: section")->required();
  app.add_option("--set", sets, "override a key: --set policy_training.episodes=20 (repeatable)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_flag("--resume", resume,
               "continue from <output>/<experiment>_training/train_state.bin (an error when "
               "there is none)");
  app.add_flag("--force", force, "start afresh over an earlier training state");
  app.add_flag("--allow-dirty", allow_dirty,
               "train although the source tree has uncommitted changes (recorded in the "
               "checkpoint's sidecar)");
  app.add_option("--threads", threads,
                 "threads of this process (0: one per core; default: the file's): a batch's "
                 "episodes, and validation beside them; the checkpoint does not depend on it");
  app.add_flag("--quiet", quiet, "no progress lines");
  app.add_option("--stop-after", stop_after,
                 "stop, as if killed, once N episodes of this call are done (whole batches; to "
                 "test --resume)");
  app.set_version_flag("--version", curio::version_line("curio-train"));
  if (const int code = curio::parse_command_line(app, "curio-train", argc, argv); code >= 0)
    return code;
  std::string command;
  for (int i = 0; i < argc; ++i) command += (i ? " " : "") + std::string(argv[i]);
  curio::exit_on_interrupt("curio-train");
  return curio::run_tool("curio-train", [&] {
    curio::setup_logging(quiet ? "warn" : "info");
    const curio::Experiment e = curio::load_experiment(file, sets);
    curio::TrainOptions options;
    options.resume = resume;
    options.force = force;
    options.allow_dirty = allow_dirty;
    options.progress = !quiet;
    options.command = command;
    options.stop_after = stop_after;
    options.threads = threads;
    const std::unique_ptr<curio::ProcessGroup> world = curio::launched_group(&argc, &argv);
    options.group = world.get();
    const bool report = !world || world->rank() == 0;
    const curio::TrainSummary s =
        e.sweep.present ? curio::train_sweep(file, sets, options) : curio::train_policy(e, options);
    if (report)
      std::printf("episodes %d, best episode %d, best validation recall %.4f\n", s.episodes_done,
                  s.best_episode, s.best_validation);
    return 0;
  });
}
