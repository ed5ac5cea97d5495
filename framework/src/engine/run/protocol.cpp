// SPDX-License-Identifier: MIT
// The shared protocol rules (curio/engine/run/protocol.hpp).
#include <curio/engine/run/protocol.hpp>

#include <utility>

namespace curio {
namespace {

uint64_t name_hash(const std::string& s) {
  uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

}  // namespace

RolloutOptions rollout_options(const Experiment& e) {
  RolloutOptions ro;
  ro.dialog = e.dialog_settings();
  ro.recognition_every = e.protocol.recognition_every;
  return ro;
}

int fold_size(const Protocol& p, long long size) {
  if (size >= static_cast<long long>(p.folds) * p.images_per_fold) return p.images_per_fold;
  if (p.fit_to_data && size >= p.folds) return static_cast<int>(size / p.folds);
  return 0;
}

FoldImages fold_images(int folds, int images_per_fold, int fold) {
  FoldImages f;
  for (int j = 0; j < folds * images_per_fold; ++j)
    (j / images_per_fold == fold ? f.fold : f.heldout).push_back(j);
  return f;
}

uint64_t evaluation_fold_seed(uint64_t seed, const std::string& dataset, int fold) {
  return Rng(seed).derive(name_hash(dataset)).derive(static_cast<uint64_t>(fold)).next_u64();
}

uint64_t pretraining_seed(uint64_t seed, const std::string& dataset) {
  return Rng(seed).derive(name_hash("pretrain")).derive(name_hash(dataset)).next_u64();
}

uint64_t validation_fold_seed(uint64_t seed, int fold) {
  return Rng(seed).derive(0x76616cull).derive(static_cast<uint64_t>(fold)).next_u64();  // "val"
}

Rng training_episode_stream(uint64_t seed, int episode) {
  return Rng(seed).derive(0x747261696eull).derive(static_cast<uint64_t>(episode));  // "train"
}

std::vector<int> sample_images(int size, int n, Rng rng) {
  std::vector<int> all(static_cast<size_t>(size));
  for (int i = 0; i < size; ++i) all[static_cast<size_t>(i)] = i;
  for (int i = 0; i < n; ++i)
    std::swap(all[static_cast<size_t>(i)], all[static_cast<size_t>(i + rng.below(size - i))]);
  all.resize(static_cast<size_t>(n));
  return all;
}

}  // namespace curio
