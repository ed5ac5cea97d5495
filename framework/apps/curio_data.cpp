// SPDX-License-Identifier: MIT
// curio-data: dataset tools; `generate` renders CLEVR-style scenes with curio's ray caster.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <curio/engine/file_util.hpp>
#include <curio/engine/render.hpp>
#include <curio/errors.hpp>
#include <curio/rng.hpp>
#include <exception>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
namespace render = curio::render;

// ---- generate -------------------------------------------------------------------------------

struct GenerateOptions {
  std::string split;
  int count = -1;  // -1: the default train/val/test layout
  uint64_t seed = 0;
  std::string out;
  int width = 480;
  int height = 320;
  int first_index = 0;
  std::string subset = "train";
  int threads = 0;
  int supersample = 2;
  int shadow_samples = 2;
  bool stats = false;
};

/// The paper's split sizes (design.md section 3): 1800 images per synthetic split.
struct SubsetSize {
  const char* name;
  int count;
};
constexpr SubsetSize kDefaultSubsets[] = {{"train", 900}, {"val", 300}, {"test", 600}};

/// The random stream of a subset, so that train, val and test never share scenes and
/// `--count N --subset train` reproduces the first N images of the default train folder.
uint64_t subset_stream(const std::string& subset) {
  if (subset == "train") return 1;
  if (subset == "val") return 2;
  if (subset == "test") return 3;
  uint64_t h = 1469598103934665603ull;  // FNV-1a for any other name
  for (unsigned char c : subset) h = (h ^ c) * 1099511628211ull;
  return h | (uint64_t{1} << 63);
}

std::string image_name(const std::string& split, int index) {
  char digits[16];
  std::snprintf(digits, sizeof digits, "%06d", index);
  return split + "_" + digits + ".png";
}

struct Timing {
  double sample_s = 0, render_s = 0, write_s = 0;
};

/// Renders images [first, first + count) of one subset into dir (dir/images, dir/scenes.json).
Timing generate_subset(const GenerateOptions& opt, const render::SplitSpec& spec,
                       const std::string& subset, int first, int count, const fs::path& dir) {
  fs::create_directories(dir / "images");
  const curio::Rng subset_rng = curio::Rng(opt.seed).derive(subset_stream(subset));
  render::RenderOptions ropt;
  ropt.width = opt.width;
  ropt.height = opt.height;
  ropt.supersample = opt.supersample;
  ropt.shadow_samples = opt.shadow_samples;
  ropt.threads = 1;  // parallel over images instead: no per-row thread start-up

  std::vector<nlohmann::json> scenes(count);
  std::atomic<int> next{0};
  std::mutex mu;
  Timing total;
  std::exception_ptr failure;
  auto worker = [&] {
    Timing local;
    for (;;) {
      const int k = next.fetch_add(1);
      if (k >= count) break;
      {
        std::lock_guard<std::mutex> lock(mu);
        if (failure) break;
      }
      try {
        const int index = first + k;
        // Each image has its own stream: the result is independent of the thread count
        // and of --first-index.
        curio::Rng rng = subset_rng.derive(static_cast<uint64_t>(index));
        const auto t0 = std::chrono::steady_clock::now();
        const render::SampledScene scene = render::sample_scene(spec, rng);
        const auto t1 = std::chrono::steady_clock::now();
        const cv::Mat image = render::render_scene(scene, ropt);
        const auto t2 = std::chrono::steady_clock::now();
        std::vector<uchar> png;
        // An explicit compression level keeps the bytes stable across OpenCV defaults; 3
        // encodes twice as fast as 6 for files 20% larger.
        if (!cv::imencode(".png", image, png, {cv::IMWRITE_PNG_COMPRESSION, 3}))
          throw curio::Error("cannot encode a PNG image");
        const std::string name = image_name(spec.name, index);
        curio::write_file_atomic((dir / "images" / name).string(),
                                 std::string(png.begin(), png.end()));
        scenes[k] = render::scene_to_json(scene, subset, index, name, opt.width, opt.height);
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
  int threads = opt.threads > 0
                    ? opt.threads
                    : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::max(1, std::min(threads, count));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& th : pool) th.join();
  if (failure) std::rethrow_exception(failure);

  const nlohmann::json file =
      render::scene_file_json(std::move(scenes), subset, spec.name, opt.width, opt.height);
  curio::write_file_atomic((dir / "scenes.json").string(), file.dump() + "\n");
  return total;
}

int run_generate(const GenerateOptions& opt) {
  const render::SplitSpec spec = render::split_spec(opt.split);
  if (opt.width < 16 || opt.height < 16 || opt.width > 8192 || opt.height > 8192)
    throw curio::Error("--width and --height must be in 16..8192");
  if (opt.first_index < 0) throw curio::Error("--first-index must be >= 0");
  if (opt.supersample < 1 || opt.supersample > 8) throw curio::Error("--supersample must be 1..8");
  if (opt.shadow_samples < 1 || opt.shadow_samples > 64)
    throw curio::Error("--shadow-samples must be 1..64");

  const auto start = std::chrono::steady_clock::now();
  Timing timing;
  int images = 0;
  auto add = [&](const Timing& t) {
    timing.sample_s += t.sample_s;
    timing.render_s += t.render_s;
    timing.write_s += t.write_s;
  };
  if (opt.count >= 0) {
    add(generate_subset(opt, spec, opt.subset, opt.first_index, opt.count, opt.out));
    images = opt.count;
  } else {
    for (const auto& s : kDefaultSubsets) {
      add(generate_subset(opt, spec, s.name, opt.first_index, s.count, fs::path(opt.out) / s.name));
      images += s.count;
    }
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (opt.stats) {
    std::printf(
        "curio-data generate: %d images of %dx%d (split %s) in %.2f s wall: %.2f images/s\n"
        "  thread-seconds: sampling %.2f, rendering %.2f, encoding+writing %.2f\n",
        images, opt.width, opt.height, spec.name.c_str(), wall, wall > 0 ? images / wall : 0.0,
        timing.sample_s, timing.render_s, timing.write_s);
  }
  return 0;
}

void add_generate_command(CLI::App& app, GenerateOptions* opt, CLI::App** cmd) {
  CLI::App* sub = app.add_subcommand(
      "generate",
      "Renders CLEVR-style scenes (5 to 10 objects each) of one split's vocabulary. "
      "Writes DIR/images/<split>_NNNNNN.png and DIR/scenes.json (CLEVR's scene format plus "
      "per-object bbox, image_size and schema). Without --count it writes the paper's "
      "layout: DIR/train (900 images), DIR/val (300) and DIR/test (600). The same "
      "arguments always give byte-identical files.");
  std::vector<std::string> names = render::split_names();
  sub->add_option("--split", opt->split, "vocabulary: standard, novel or mixed")
      ->required()
      ->check(CLI::IsMember(names));
  sub->add_option("--count", opt->count,
                  "images to write directly into DIR (default: 900/300/600 into "
                  "DIR/train, DIR/val, DIR/test)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--seed", opt->seed, "random seed")->capture_default_str();
  sub->add_option("--out", opt->out, "output directory DIR")->required();
  sub->add_option("--width", opt->width, "image width in pixels")->capture_default_str();
  sub->add_option("--height", opt->height, "image height in pixels")->capture_default_str();
  sub->add_option("--first-index", opt->first_index,
                  "image_index of the first image (image i always shows the same scene)")
      ->capture_default_str();
  sub->add_option("--subset", opt->subset,
                  "the scenes' \"split\" field with --count (train, val, test, ...); each "
                  "subset has its own random stream")
      ->capture_default_str();
  sub->add_option("--threads", opt->threads,
                  "worker threads (0: all cores); the output does not depend on it")
      ->capture_default_str();
  sub->add_option("--supersample", opt->supersample, "n x n samples per pixel")
      ->capture_default_str();
  sub->add_option("--shadow-samples", opt->shadow_samples,
                  "shadow rays per lamp per sample (soft shadows)")
      ->capture_default_str();
  sub->add_flag("--stats", opt->stats, "print the time taken and images per second");
  *cmd = sub;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"curio-data: makes and imports datasets for curio.", "curio-data"};
  app.require_subcommand(1);
  GenerateOptions generate;
  CLI::App* generate_cmd = nullptr;
  add_generate_command(app, &generate, &generate_cmd);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::cerr << "curio-data: " << e.what() << " (see curio-data --help)\n";
    return 1;
  }
  try {
    if (generate_cmd->parsed()) return run_generate(generate);
  } catch (const std::exception& e) {
    std::cerr << "curio-data: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
