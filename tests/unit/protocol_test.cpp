// SPDX-License-Identifier: MIT
// Unit under test: the protocol rules shared by curio-run and curio-train
// (curio/engine/run/protocol.hpp): fold splits, seeds and the rollout options of a file.
#include <curio/engine/run/protocol.hpp>

#include <algorithm>
#include <set>

#include <gtest/gtest.h>

namespace curio {
namespace {

TEST(Protocol, AFoldAndItsHeldOutImagesPartitionTheDataset) {
  const FoldImages f = fold_images(3, 4, 1);
  EXPECT_EQ(f.fold, (std::vector<int>{4, 5, 6, 7}));
  EXPECT_EQ(f.heldout, (std::vector<int>{0, 1, 2, 3, 8, 9, 10, 11}));
  EXPECT_TRUE(fold_images(1, 5, 0).heldout.empty());
}

// Every result file depends on these streams: a change here changes every table, so it
// must be deliberate (and the pinned values updated with the docs' numbers).
TEST(Protocol, SeedsAreStableAndDistinct) {
  EXPECT_EQ(evaluation_fold_seed(2018, "standard", 0), evaluation_fold_seed(2018, "standard", 0));
  std::set<uint64_t> seen;
  for (const char* d : {"standard", "novel", "mixed"})
    for (int f = 0; f < 12; ++f) seen.insert(evaluation_fold_seed(2018, d, f));
  for (int f = 0; f < 12; ++f) seen.insert(validation_fold_seed(2018, f));
  seen.insert(pretraining_seed(2018, "standard"));
  seen.insert(pretraining_seed(2018, "mixed"));
  EXPECT_EQ(seen.size(), 3u * 12u + 12u + 2u);
  EXPECT_EQ(evaluation_fold_seed(2018, "standard", 3), 8902702900293028846ull);
  EXPECT_EQ(validation_fold_seed(2018, 2), 2083043097625350858ull);
  EXPECT_EQ(training_episode_stream(2018, 7).next_u64(), 6597259712964196833ull);
}

TEST(Protocol, SampledImagesAreDistinctAndDeterministic) {
  const std::vector<int> a = sample_images(30, 10, Rng(5));
  EXPECT_EQ(a, sample_images(30, 10, Rng(5)));
  EXPECT_NE(a, sample_images(30, 10, Rng(6)));
  std::vector<int> sorted = a;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::unique(sorted.begin(), sorted.end()), sorted.end());
  EXPECT_GE(sorted.front(), 0);
  EXPECT_LT(sorted.back(), 30);
  std::vector<int> all = sample_images(6, 6, Rng(1));
  std::sort(all.begin(), all.end());
  EXPECT_EQ(all, (std::vector<int>{0, 1, 2, 3, 4, 5}));
}

TEST(Protocol, RolloutOptionsComeFromTheFile) {
  Experiment e;
  e.protocol.rounds = 17;
  e.protocol.dialog_end = DialogEnd::all_confirmed;
  e.protocol.threshold_floor = 0.8;
  e.protocol.recognition_every = 3;
  e.vision_training.steps = 9;
  e.vision_training.enabled = false;
  const RolloutOptions ro = rollout_options(e);
  EXPECT_EQ(ro.dialog.rounds, 17);
  EXPECT_EQ(ro.dialog.dialog_end, DialogEnd::all_confirmed);
  EXPECT_EQ(ro.dialog.threshold_floor, 0.8);
  EXPECT_EQ(ro.recognition_every, 3);
  EXPECT_EQ(ro.dialog.training.steps, 9);
  EXPECT_FALSE(ro.dialog.training.enabled);
  EXPECT_FALSE(ro.training_policy);
  EXPECT_EQ(ro.initial_vision_state, nullptr);
}

}  // namespace
}  // namespace curio
