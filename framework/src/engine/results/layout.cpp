// SPDX-License-Identifier: MIT
// The layout of a results directory (curio/engine/results/layout.hpp).
#include <curio/engine/results/layout.hpp>

#include <cstdio>

#include <curio/engine/config/path_names.hpp>

namespace curio {
namespace {

std::string fold_name(int fold, const char* suffix) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "fold_%02d%s", fold, suffix);
  return buf;
}

}  // namespace

std::filesystem::path unit_directory(const std::filesystem::path& results, const std::string& label,
                                     const std::string& dataset, const std::string& replicate) {
  std::filesystem::path dir = results / label_directory(label) / dataset;
  return replicate.empty() ? dir : dir / replicate;
}

std::vector<std::string> replicate_directories(const std::vector<uint64_t>& seeds) {
  if (seeds.size() <= 1) return {""};
  std::vector<std::string> out;
  for (uint64_t s : seeds) out.push_back("seed_" + std::to_string(s));
  return out;
}

std::string fold_file_name(int fold) { return fold_name(fold, ".csv"); }
std::string recognition_file_name(int fold) { return fold_name(fold, "_recognition.csv"); }
std::string bound_file_name(int fold) { return fold_name(fold, "_bound.csv"); }
std::string fold_error_name(int fold) { return fold_name(fold, ".error"); }

std::string checkpoint_sidecar(const std::string& checkpoint) { return checkpoint + ".json"; }

}  // namespace curio
