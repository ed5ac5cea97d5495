// SPDX-License-Identifier: MIT
// Rendering embedded splits into dataset directories (curio/engine/generate.hpp).
#include <curio/engine/generate.hpp>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <spdlog/spdlog.h>

#include <curio/engine/file_util.hpp>
#include <curio/engine/render.hpp>
#include <curio/errors.hpp>

namespace curio {
namespace fs = std::filesystem;

namespace {
uint64_t subset_stream(const std::string& subset) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : subset) h = (h ^ c) * 0x100000001b3ull;
  return h;
}
}  // namespace

void generate_dataset(const GenerateSpec& spec, const std::string& directory) {
  render::SplitSpec split;
  try {
    split = render::split_spec(spec.split);
  } catch (const std::exception& e) {
    throw ConfigError(std::string("generate: ") + e.what());
  }
  StagingDirectory staging(directory);
  const fs::path tmp(staging.path());
  fs::create_directories(tmp / "images");

  // Each image has its own stream, derived from (seed, subset, index): the files do not
  // depend on the thread count, and subsets never share scenes.
  const Rng root = Rng(spec.seed).derive(subset_stream(spec.subset));
  std::vector<nlohmann::json> scenes(spec.count);
  std::atomic<int> next{0};
  std::string error;
  std::mutex error_mutex;
  render::RenderOptions ro;
  ro.width = spec.width;
  ro.height = spec.height;
  ro.threads = 1;
  auto worker = [&] {
    for (int i = next++; i < spec.count; i = next++) {
      try {
        Rng rng = root.derive(static_cast<uint64_t>(i));
        const render::SampledScene scene = render::sample_scene(split, rng);
        char name[64];
        std::snprintf(name, sizeof name, "%s_%s_%06d.png", spec.split.c_str(),
                      spec.subset.c_str(), i);
        const cv::Mat image = render::render_scene(scene, ro);
        if (!cv::imwrite((tmp / "images" / name).string(), image,
                         {cv::IMWRITE_PNG_COMPRESSION, 6}))
          throw Error(std::string("cannot write image ") + name);
        scenes[i] = render::scene_to_json(scene, spec.subset, i, name, spec.width, spec.height);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (error.empty()) error = e.what();
        next = spec.count;
      }
    }
  };
  const int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (!error.empty()) throw Error("generate " + spec.split + "/" + spec.subset + ": " + error);
  const nlohmann::json file =
      render::scene_file_json(std::move(scenes), spec.subset, spec.split, spec.width, spec.height);
  write_file_atomic((tmp / "scenes.json").string(), file.dump(1) + "\n");
  staging.commit();
}

}  // namespace curio
