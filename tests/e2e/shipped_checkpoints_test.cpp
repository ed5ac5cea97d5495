// SPDX-License-Identifier: MIT
// Unit under test: the checkpoints shipped in experiments/checkpoints/, run as an experiment
// would run them (curio-run, the learned plug-in, clevr_features) on a small slice of the
// Standard *validation* split: 2 folds of 12 images, T = 50 (5 s; minutes under ASan).
// Each one that the docs say beats Entropy+Context must beat it there at R@50 and in AUC
// (at this commit: curio 0.950 and 0.740, paper_self 0.897 and 0.656, correcting 0.950 and
// 0.739, against 0.712 and 0.435); the paper's exact network (docs/learned_policy.md: it
// over-smooths and does not) must load and run.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <curio/engine/results/summary.hpp>

#include "support/tool_runner.hpp"

namespace {

namespace fs = std::filesystem;

TEST(ShippedCheckpoints, EachBeatsEntropyContextOnValidation) {
  curio::testing::ScratchDir dir("shipped_checkpoints");
  ::setenv("CURIO_CACHE_DIR", (dir.path() / "cache").c_str(), 1);
  const std::string ckpt = std::string(CURIO_TEST_SOURCE_DIR) + "/experiments/checkpoints/";
  const fs::path yaml = dir.path() / "val.yaml";
  std::ofstream(yaml) << "schema_version: 1\n"
                         "experiment: val\n"
                         "seed: 2018\n"
                         "datasets:\n"
                         "  standard_val: {generate: {split: standard, subset: val, count: 24}}\n"
                         "evaluate: [standard_val]\n"
                         "protocol: {folds: 2, images_per_fold: 12, rounds: 50, recall_at: [50]}\n"
                         "vision: {type: clevr_features}\n"
                         "oracle: {type: clevr}\n"
                         "policies:\n"
                         "  - {label: E+C, type: entropy_context}\n"
                         "  - {label: curio, type: learned, params: {checkpoint: " +
                             ckpt +
                             "learned.ckpt}}\n"
                             "  - {label: paper_self, type: learned, params: {checkpoint: " +
                             ckpt +
                             "paper_self.ckpt, architecture: paper, spatial_inputs: false, "
                             "self_weight: true}}\n"
                             "  - {label: paper, type: learned, params: {checkpoint: " +
                             ckpt +
                             "paper.ckpt, architecture: paper, spatial_inputs: false}}\n"
                             "  - {label: correcting, type: learned, params: {checkpoint: " +
                             ckpt + "correcting.ckpt, mask: answered, source_input: true}}\n";
  const auto r = curio::testing::run_command(
      std::string(CURIO_TEST_BIN_DIR) + "/curio-run " + curio::testing::shell_quote(yaml.string()) +
          " --quiet --set output_dir=" +
          curio::testing::shell_quote((dir.path() / "out").string()) +
          " --set datasets.standard_val.path=" +
          curio::testing::shell_quote((dir.path() / "val").string()),
      dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.all();
  std::map<std::string, std::map<std::string, double>> mean;  // policy -> metric -> mean
  for (const curio::SummaryEntry& e :
       curio::read_summary_json((dir.path() / "out" / "val" / "summary.json").string()))
    mean[e.policy][e.metric] = e.stat.mean;
  ASSERT_EQ(mean.size(), 5u);
  for (const char* policy : {"curio", "paper_self", "correcting"}) {
    EXPECT_GT(mean[policy]["R@50"], mean["E+C"]["R@50"]) << policy;
    EXPECT_GT(mean[policy]["AUC"], mean["E+C"]["AUC"]) << policy;
    std::printf("%s: R@50 %.3f AUC %.3f (E+C: %.3f, %.3f)\n", policy, mean[policy]["R@50"],
                mean[policy]["AUC"], mean["E+C"]["R@50"], mean["E+C"]["AUC"]);
  }
  EXPECT_GT(mean["paper"]["R@50"], 0.3);  // it plays real dialogs, if weaker ones
}

}  // namespace
