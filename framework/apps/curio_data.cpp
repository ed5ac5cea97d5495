// SPDX-License-Identifier: MIT
// curio-data: dataset tools: `generate` renders CLEVR-style scenes with curio's ray caster,
// `import-clevr` and `import-boxes` turn real data into curio datasets.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <curio/core/schema_io.hpp>
#include <curio/engine/config/tool.hpp>
#include <curio/engine/data/boxes_import.hpp>
#include <curio/engine/data/clevr_import.hpp>
#include <curio/engine/data/generate.hpp>
#include <curio/engine/files/file_util.hpp>
#include <curio/engine/files/output_dir.hpp>
#include <curio/errors.hpp>
#include <curio/render/render.hpp>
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
  bool force = false;
};

/// The paper's split sizes (docs/semantics.md, Scenes): 1800 images per synthetic split.
struct SubsetSize {
  const char* name;
  int count;
};
constexpr SubsetSize kDefaultSubsets[] = {{"train", 900}, {"val", 300}, {"test", 600}};

int run_generate(const GenerateOptions& opt) {
  const render::SplitSpec spec = render::split_spec(opt.split);
  if (opt.width < 16 || opt.height < 16 || opt.width > 8192 || opt.height > 8192)
    throw curio::Error("--width and --height must be in 16..8192");
  if (opt.first_index < 0) throw curio::Error("--first-index must be >= 0");
  if (opt.supersample < 1 || opt.supersample > 8) throw curio::Error("--supersample must be 1..8");
  if (opt.shadow_samples < 1 || opt.shadow_samples > 64)
    throw curio::Error("--shadow-samples must be 1..64");

  const auto start = std::chrono::steady_clock::now();
  curio::GenerateTiming timing;
  curio::RenderSettings settings;
  settings.first_index = opt.first_index;
  settings.threads = opt.threads;
  settings.supersample = opt.supersample;
  settings.shadow_samples = opt.shadow_samples;
  int images = 0;
  auto add = [&](const curio::GenerateTiming& t) {
    timing.sample_s += t.sample_s;
    timing.render_s += t.render_s;
    timing.write_s += t.write_s;
  };
  // Rendered aside and moved into place whole: an interrupted run leaves no half dataset.
  curio::StagingDirectory staging(opt.out, "dataset", opt.force);
  if (opt.count >= 0) {
    add(curio::render_subset(opt.split, opt.subset, opt.seed, opt.count, opt.width, opt.height,
                             settings, staging.path()));
    images = opt.count;
  } else {
    for (const auto& s : kDefaultSubsets) {
      const std::string sub = (fs::path(staging.path()) / s.name).string();
      add(curio::render_subset(opt.split, s.name, opt.seed, s.count, opt.width, opt.height,
                               settings, sub));
      curio::mark_output_directory(sub, "dataset");
      images += s.count;
    }
  }
  staging.commit();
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
  sub->add_option("--seed", opt->seed, "random seed")
      ->capture_default_str()
      ->check(CLI::Validator([](std::string& v) { return curio::unsigned_problem(v); }, "UINT"));
  sub->add_option("--out", opt->out, "output directory DIR (new or empty)")->required();
  sub->add_flag("--force", opt->force, "replace DIR if it holds an earlier curio dataset");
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

// ---- import-clevr and import-boxes -----------------------------------------------------------

struct ImportOptions {
  std::string scenes, labels, images, out, schema = "arid";
  bool force = false;
};

void add_import_commands(CLI::App& app, ImportOptions* opt, CLI::App** clevr, CLI::App** boxes) {
  CLI::App* c = app.add_subcommand(
      "import-clevr",
      "Turns CLEVR v1.0 scenes and renders into a curio dataset: DIR2/images (the renders) "
      "and DIR2/scenes.json with every object kept in order, plus boxes from each image's "
      "own camera (fitted to the objects' pixel_coords) and CLEVR's schema.");
  c->add_option("--scenes", opt->scenes, "CLEVR scene file (e.g. CLEVR_val_scenes.json)")
      ->required();
  c->add_option("--images", opt->images, "directory of the renders it names")->required();
  c->add_option("--out", opt->out, "output dataset directory DIR2 (new or empty)")->required();
  c->add_flag("--force", opt->force, "replace DIR2 if it holds an earlier curio dataset");
  *clevr = c;
  CLI::App* b = app.add_subcommand(
      "import-boxes",
      "Turns photos with object boxes and attribute labels (the paper's ARID format, "
      "docs/datasets.md) into a curio dataset.");
  b->add_option("--labels", opt->labels,
                "JSON file: {\"images\": [{\"file\", \"objects\": "
                "[{\"bbox\", \"labels\"}]}]}")
      ->required();
  b->add_option("--images", opt->images, "directory the files are relative to")->required();
  b->add_option("--schema", opt->schema, "schema name or .yaml file")->capture_default_str();
  b->add_option("--out", opt->out, "output dataset directory (new or empty)")->required();
  b->add_flag("--force", opt->force, "replace it if it holds an earlier curio dataset");
  *boxes = b;
}

int run_import_clevr(const ImportOptions& opt) {
  const curio::ClevrImportSummary s =
      curio::import_clevr(opt.scenes, opt.images, opt.out, opt.force);
  std::printf(
      "imported %d scenes, %d objects into %s (camera fit: median rms %.2f px, worst "
      "object %.2f px)\n",
      s.scenes, s.objects, opt.out.c_str(), s.median_rms_px, s.max_px);
  return 0;
}

int run_import_boxes(const ImportOptions& opt) {
  const auto schema = curio::load_schema(opt.schema);
  const curio::BoxesImportSummary s =
      curio::import_boxes(opt.labels, opt.images, *schema, opt.schema, opt.out, opt.force);
  std::printf("imported %d images, %d objects into %s (schema %s)\n", s.images, s.objects,
              opt.out.c_str(), schema->name.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"curio-data: makes and imports datasets for curio.", "curio-data"};
  app.require_subcommand(1);
  GenerateOptions generate;
  CLI::App* generate_cmd = nullptr;
  add_generate_command(app, &generate, &generate_cmd);
  ImportOptions import;
  CLI::App *clevr_cmd = nullptr, *boxes_cmd = nullptr;
  add_import_commands(app, &import, &clevr_cmd, &boxes_cmd);
  app.set_version_flag("--version", curio::version_line("curio-data"));
  if (const int code = curio::parse_command_line(app, "curio-data", argc, argv); code >= 0)
    return code;
  curio::setup_logging("info");  // progress on stderr; stdout keeps each command's result
  try {
    if (generate_cmd->parsed()) return run_generate(generate);
    if (clevr_cmd->parsed()) return run_import_clevr(import);
    if (boxes_cmd->parsed()) return run_import_boxes(import);
  } catch (const std::exception& e) {
    std::cerr << "curio-data: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
