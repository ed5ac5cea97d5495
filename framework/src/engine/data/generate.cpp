// SPDX-License-Identifier: MIT
// Rendering synthetic splits (curio/engine/data/generate.hpp).
#include <curio/engine/data/generate.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <vector>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <curio/engine/files/file_util.hpp>
#include <curio/errors.hpp>
#include <curio/render/render.hpp>
#include <curio/util/parallel.hpp>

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

namespace {

// What every image of one subset shares.
struct SubsetJob {
  render::SplitSpec split;
  std::string subset;
  Rng subset_rng;
  render::RenderOptions options;
  fs::path dir;
  int first_index = 0;
};

render::SplitSpec split_spec_or_config_error(const std::string& split_name) {
  try {
    return render::split_spec(split_name);
  } catch (const std::exception& e) {
    throw ConfigError(std::string("generate: ") + e.what());
  }
}

render::RenderOptions image_options(int width, int height, const RenderSettings& settings) {
  render::RenderOptions ropt;
  ropt.width = width;
  ropt.height = height;
  ropt.supersample = settings.supersample;
  ropt.shadow_samples = settings.shadow_samples;
  ropt.threads = 1;  // parallel over images instead: no per-row thread start-up
  return ropt;
}

// Image k of the subset: samples and renders it, writes images/<split>_<index>.png and
// puts its scene in `scene`. Returns the time each step took.
GenerateTiming render_image(const SubsetJob& job, int k, nlohmann::json& scene) {
  GenerateTiming t;
  const int index = job.first_index + k;
  // Each image has its own stream: the result is independent of the thread count
  // and of the first index.
  Rng rng = job.subset_rng.derive(static_cast<uint64_t>(index));
  const auto t0 = std::chrono::steady_clock::now();
  const render::SampledScene sampled = render::sample_scene(job.split, rng);
  const auto t1 = std::chrono::steady_clock::now();
  const cv::Mat image = render::render_scene(sampled, job.options);
  const auto t2 = std::chrono::steady_clock::now();
  std::vector<uchar> png;
  // An explicit compression level keeps the bytes stable across OpenCV defaults; 3
  // encodes twice as fast as 6 for files 20% larger.
  if (!cv::imencode(".png", image, png, {cv::IMWRITE_PNG_COMPRESSION, 3}))
    throw Error("cannot encode a PNG image");
  char name[64];
  std::snprintf(name, sizeof name, "%s_%06d.png", job.split.name.c_str(), index);
  write_file_atomic((job.dir / "images" / name).string(), std::string(png.begin(), png.end()));
  scene = render::scene_to_json(sampled, job.subset, index, name, job.options.width,
                                job.options.height);
  const auto t3 = std::chrono::steady_clock::now();
  t.sample_s = std::chrono::duration<double>(t1 - t0).count();
  t.render_s = std::chrono::duration<double>(t2 - t1).count();
  t.write_s = std::chrono::duration<double>(t3 - t2).count();
  t.bytes = png.size();
  return t;
}

// What the workers share: the progress count and the time the subset started.
struct Progress {
  std::atomic<int> done{0};
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
};

// A line at every tenth of a subset of 20 images or more (60 images are 8 s on 2 cores),
// with the time left at the rate so far, and after the first image an estimate of the whole
// (time and disk) from what it took: a big generation is never silent, nor a surprise.
void report_progress(Progress& q, int count, int threads, std::uintmax_t bytes) {
  const int d = q.done.fetch_add(1) + 1;
  if (count < 20 || d == count) return;
  const double spent =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - q.started).count();
  if (d == 1)
    spdlog::info(
        "rendering {} images: the first took {:.2f} s and {:.0f} KB, so about "
        "{:.0f} s on {} thread{} and {:.1f} MB in all",
        count, spent, bytes / 1024.0, spent * count / threads, threads, threads == 1 ? "" : "s",
        bytes * static_cast<double>(count) / (1 << 20));
  if (d * 10 / count == (d - 1) * 10 / count) return;
  spdlog::info("rendered {} of {} images, about {:.0f} s left", d, count, spent / d * (count - d));
}

}  // namespace

GenerateTiming render_subset(const std::string& split_name, const std::string& subset,
                             uint64_t seed, int count, int width, int height,
                             const RenderSettings& settings, const std::string& directory) {
  const render::SplitSpec split = split_spec_or_config_error(split_name);
  const fs::path dir(directory);
  fs::create_directories(dir / "images");
  const SubsetJob job{split,
                      subset,
                      Rng(seed).derive(split_stream(split.name)).derive(subset_stream(subset)),
                      image_options(width, height, settings),
                      dir,
                      settings.first_index};
  std::vector<nlohmann::json> scenes(count);
  Progress progress;
  const int threads = thread_count(settings.threads, count);
  std::vector<GenerateTiming> per_thread(static_cast<size_t>(threads));
  parallel_for(count, threads, [&](int k, int slot) {
    const GenerateTiming t = render_image(job, k, scenes[static_cast<size_t>(k)]);
    per_thread[static_cast<size_t>(slot)] += t;
    report_progress(progress, count, threads, t.bytes);
  });
  GenerateTiming total;
  for (const GenerateTiming& t : per_thread) total += t;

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
