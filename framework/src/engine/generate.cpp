// SPDX-License-Identifier: MIT
// Rendering synthetic splits (curio/engine/generate.hpp).
#include <curio/engine/generate.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <curio/engine/file_util.hpp>
#include <curio/render/render.hpp>
#include <curio/errors.hpp>

namespace curio {
namespace fs = std::filesystem;

uint64_t subset_stream(const std::string& subset) {
  if (subset == "train") return 1;
  if (subset == "val") return 2;
  if (subset == "test") return 3;
  uint64_t h = 1469598103934665603ull;  // FNV-1a for any other name
  for (unsigned char c : subset) h = (h ^ c) * 1099511628211ull;
  return h | (uint64_t{1} << 63);
}

uint64_t split_stream(const std::string& split) {
  uint64_t h = 1469598103934665603ull;  // FNV-1a
  for (unsigned char c : split) h = (h ^ c) * 1099511628211ull;
  return h;
}

GenerateTiming render_subset(const std::string& split_name, const std::string& subset,
                             uint64_t seed, int count, int width, int height,
                             const RenderSettings& settings, const std::string& directory) {
  render::SplitSpec split;
  try {
    split = render::split_spec(split_name);
  } catch (const std::exception& e) {
    throw ConfigError(std::string("generate: ") + e.what());
  }
  const fs::path dir(directory);
  fs::create_directories(dir / "images");
  const Rng subset_rng = Rng(seed).derive(split_stream(split.name)).derive(subset_stream(subset));
  render::RenderOptions ropt;
  ropt.width = width;
  ropt.height = height;
  ropt.supersample = settings.supersample;
  ropt.shadow_samples = settings.shadow_samples;
  ropt.threads = 1;  // parallel over images instead: no per-row thread start-up

  std::vector<nlohmann::json> scenes(count);
  std::atomic<int> next{0};
  std::mutex mu;
  GenerateTiming total;
  std::exception_ptr failure;
  auto worker = [&] {
    GenerateTiming local;
    for (;;) {
      const int k = next.fetch_add(1);
      if (k >= count) break;
      {
        std::lock_guard<std::mutex> lock(mu);
        if (failure) break;
      }
      try {
        const int index = settings.first_index + k;
        // Each image has its own stream: the result is independent of the thread count
        // and of the first index.
        Rng rng = subset_rng.derive(static_cast<uint64_t>(index));
        const auto t0 = std::chrono::steady_clock::now();
        const render::SampledScene scene = render::sample_scene(split, rng);
        const auto t1 = std::chrono::steady_clock::now();
        const cv::Mat image = render::render_scene(scene, ropt);
        const auto t2 = std::chrono::steady_clock::now();
        std::vector<uchar> png;
        // An explicit compression level keeps the bytes stable across OpenCV defaults; 3
        // encodes twice as fast as 6 for files 20% larger.
        if (!cv::imencode(".png", image, png, {cv::IMWRITE_PNG_COMPRESSION, 3}))
          throw Error("cannot encode a PNG image");
        char name[64];
        std::snprintf(name, sizeof name, "%s_%06d.png", split.name.c_str(), index);
        write_file_atomic((dir / "images" / name).string(), std::string(png.begin(), png.end()));
        scenes[k] = render::scene_to_json(scene, subset, index, name, width, height);
        const auto t3 = std::chrono::steady_clock::now();
        local.sample_s += std::chrono::duration<double>(t1 - t0).count();
        local.render_s += std::chrono::duration<double>(t2 - t1).count();
        local.write_s += std::chrono::duration<double>(t3 - t2).count();
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!failure) failure = std::current_exception();
        break;
      }
    }
    std::lock_guard<std::mutex> lock(mu);
    total.sample_s += local.sample_s;
    total.render_s += local.render_s;
    total.write_s += local.write_s;
  };
  int threads = settings.threads > 0
                    ? settings.threads
                    : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::max(1, std::min(threads, count));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& th : pool) th.join();
  if (failure) std::rethrow_exception(failure);

  const nlohmann::json file =
      render::scene_file_json(std::move(scenes), subset, split.name, width, height);
  write_file_atomic((dir / "scenes.json").string(), file.dump() + "\n");
  return total;
}

void generate_dataset(const GenerateSpec& spec, const std::string& directory) {
  // The cache is curio's own: an earlier partial render there is replaced.
  StagingDirectory staging(directory, "dataset", /*force=*/true, "cache directory");
  render_subset(spec.split, spec.subset, spec.seed, spec.count, spec.width, spec.height,
                RenderSettings{}, staging.path());
  staging.commit();
}

}  // namespace curio
