// SPDX-License-Identifier: MIT
// curio/engine/data/generate.hpp: rendering synthetic splits into dataset directories. The one
// implementation behind both `curio-data generate` and experiments' `generate:` datasets,
// so that the same split, subset, seed and size give the same files either way.
#pragma once

#include <cstdint>
#include <string>

#include <curio/engine/config/experiment.hpp>

namespace curio {

/// How images are drawn; none of these changes which scenes are sampled.
struct RenderSettings {
  int first_index = 0;     ///< image_index of the first image (image i is always the same scene)
  int threads = 0;         ///< 0: all cores; the files do not depend on it
  int supersample = 2;     ///< n x n samples per pixel
  int shadow_samples = 2;  ///< shadow rays per lamp per sample
};

/// Thread-seconds spent per stage (for --stats).
struct GenerateTiming {
  double sample_s = 0, render_s = 0, write_s = 0;
  std::uintmax_t bytes = 0;  ///< of the PNG files written

  GenerateTiming& operator+=(const GenerateTiming& o) {
    sample_s += o.sample_s;
    render_s += o.render_s;
    write_s += o.write_s;
    bytes += o.bytes;
    return *this;
  }
};

/// The random stream of a subset: train, val and test are streams 1, 2 and 3 (any other
/// name hashes to its own), so subsets never share scenes.
uint64_t subset_stream(const std::string& subset);
/// The random stream of a split: the FNV-1a hash of its name, so that the Standard, Novel
/// and Mixed sets of one seed are sampled independently (no image index has the same
/// object count, positions or draws in all three).
uint64_t split_stream(const std::string& split);

/// Renders images [first_index, first_index + count) of `split`/`subset` into `directory`
/// (images/<split>_NNNNNN.png and scenes.json), each from
/// Rng(seed).derive(split_stream).derive(subset_stream).derive(index). Writes in place; see
/// generate_dataset() for an all-or-nothing write.
GenerateTiming render_subset(const std::string& split, const std::string& subset, uint64_t seed,
                             int count, int width, int height, const RenderSettings& settings,
                             const std::string& directory);

/// Renders `spec` into `directory` via a staging directory and a rename, so an
/// interrupted run leaves no half dataset behind.
void generate_dataset(const GenerateSpec& spec, const std::string& directory);

}  // namespace curio
