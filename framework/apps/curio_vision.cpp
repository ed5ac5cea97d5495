// SPDX-License-Identifier: MIT
// curio-vision: measures visual systems. `probe` trains a vision plug-in's classifiers on every
// true label of one dataset and prints its accuracy per concept on another; `features` times
// a plug-in's feature extraction.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <curio/engine/config/experiment.hpp>
#include <curio/engine/config/tool.hpp>
#include <curio/engine/data/dataset.hpp>
#include <curio/engine/files/file_util.hpp>
#include <curio/engine/host/plugin_host.hpp>
#include <curio/engine/host/plugin_loader.hpp>
#include <curio/engine/run/evaluation.hpp>
#include <curio/errors.hpp>
#include <curio/io/number_text.hpp>
#include <curio/vision/box_crops.hpp>
#include <curio/vision/features.hpp>

namespace {

namespace fs = std::filesystem;

struct ProbeOptions {
  std::string vision;
  std::string train;
  std::string test;
  std::string schema;
  int steps = 1000;
  double lr = 3e-3;
  int hidden = 64;
  int batch_size = 256;
  uint64_t seed = 1;
  std::string cache_dir;
  bool no_cache = false;
  std::string errors;
  std::string log_level = "warn";
  std::vector<std::string> params;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Loads a dataset directory for the probe, with an error that names the option.
curio::Dataset load_for(const std::string& option, const std::string& dir,
                        const std::string& schema, const std::string& name) {
  if (!fs::is_directory(dir))
    throw curio::ConfigError(option + ": '" + dir + "' is not a directory");
  if (!fs::exists(fs::path(dir) / "scenes.json"))
    throw curio::ConfigError(option + ": '" + dir + "' has no scenes.json (a curio dataset is " +
                             "scenes.json + images/)");
  return curio::load_dataset(dir, schema, name, true);
}

bool same_schema(const curio::AttributeSchema& a, const curio::AttributeSchema& b) {
  if (a.num_concepts() != b.num_concepts()) return false;
  for (int c = 0; c < a.num_concepts(); ++c)
    if (a.concepts[c].name != b.concepts[c].name || a.concepts[c].states != b.concepts[c].states)
      return false;
  return true;
}

/// A vision plug-in bound as an experiment slot would be: same loader, same parameter checks.
curio::BoundPlugin bind_vision(const curio::PluginRegistry& registry, const std::string& name,
                               const YAML::Node& params, const std::string& cache_dir) {
  curio::PluginSlot slot;
  slot.type = name;
  slot.label = name;
  slot.params = params;
  slot.file = "command line";
  const bool is_path = name.find('/') != std::string::npos;
  if (is_path) {
    slot.type.clear();
    slot.path = fs::absolute(name).string();
  }
  return curio::BoundPlugin(registry, curio::PluginKind::visual_system, slot, "--vision",
                            fs::current_path().string(), cache_dir);
}

/// --param key=value options into a plug-in's params (each value read as a YAML scalar).
void add_params(YAML::Node& params, const std::vector<std::string>& pairs) {
  for (const std::string& kv : pairs) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw curio::ConfigError("--param " + kv + ": expected key=value");
    params[kv.substr(0, eq)] = YAML::Load(kv.substr(eq + 1));
  }
}

struct Accuracy {
  std::vector<int> correct, total;
};

/// Accuracy of the visual system's argmax on every object of `data`; optionally appends
/// each miss as a JSON line to `misses`.
Accuracy measure(curio::VisualSystem& vis, const curio::Dataset& data, std::ostream* misses) {
  const curio::AttributeSchema& schema = *data.schema;
  Accuracy acc;
  acc.correct.assign(schema.num_concepts(), 0);
  acc.total.assign(schema.num_concepts(), 0);
  curio::VisualGraph out;
  for (int i = 0; i < data.size(); ++i) {
    vis.predict(data.view.images[i], out);
    const curio::Scene& scene = data.scenes[i];
    for (int k = 0; k < scene.num_objects(); ++k)
      for (int a = 0; a < schema.num_concepts(); ++a) {
        const int truth = scene.objects[k].states[a];
        if (truth < 0) continue;
        const int guess = out.argmax(k, a);
        ++acc.total[a];
        if (guess == truth) {
          ++acc.correct[a];
        } else if (misses) {
          nlohmann::ordered_json j;
          j["image"] = i;
          j["file"] = scene.image_filename;
          j["object"] = k;
          j["concept"] = schema.concepts[a].name;
          j["truth"] = schema.concepts[a].states[truth];
          j["predicted"] = schema.concepts[a].states[guess];
          j["p"] = out.concept_matrix(a)(k, guess);
          *misses << j.dump() << "\n";
        }
      }
  }
  return acc;
}

// The plug-in's parameters: the probe's own (hidden units, batch size, the cache) under
// any --param.
YAML::Node probe_params(const ProbeOptions& opt) {
  YAML::Node params;
  params["hidden"] = opt.hidden;
  params["batch_size"] = opt.batch_size;
  if (opt.no_cache) params["cache"] = false;
  add_params(params, opt.params);
  return params;
}

// One training request with every object of the dataset and all its true labels.
curio::TrainingRequest full_request(const curio::Dataset& train, const ProbeOptions& opt) {
  curio::TrainingRequest request;
  for (int i = 0; i < train.size(); ++i)
    for (int k = 0; k < train.scenes[i].num_objects(); ++k)
      request.examples.push_back({&train.view.images[i], k, train.scenes[i].objects[k].states});
  request.concept_active.assign(train.schema->num_concepts(), true);
  request.steps = opt.steps;
  request.learning_rate = opt.lr;
  return request;
}

// One line per concept, spaced like the docs' examples; accuracies to 4 decimals.
void print_probe_lines(const curio::AttributeSchema& schema, const Accuracy& on_test,
                       const Accuracy& on_train) {
  for (int a = 0; a < schema.num_concepts(); ++a) {
    const int n = on_test.total[a], m = on_train.total[a];
    const double accuracy = n > 0 ? static_cast<double>(on_test.correct[a]) / n : 0.0;
    const double train_accuracy = m > 0 ? static_cast<double>(on_train.correct[a]) / m : 0.0;
    const std::string line = "{\"concept\": " + nlohmann::json(schema.concepts[a].name).dump() +
                             ", \"accuracy\": " + curio::format_fixed(accuracy, 4) +
                             ", \"n\": " + std::to_string(n) +
                             ", \"train_accuracy\": " + curio::format_fixed(train_accuracy, 4) +
                             ", \"train_n\": " + std::to_string(m) + "}";
    std::cout << line << "\n";
  }
  std::cout << std::flush;
  if (!std::cout) throw curio::Error("cannot write to standard output");
}

int run_probe(const ProbeOptions& opt) {
  if (opt.steps < 0) throw curio::ConfigError("--steps: must be >= 0");
  if (!(opt.lr > 0)) throw curio::ConfigError("--lr: must be > 0");
  const curio::Dataset train = load_for("--train", opt.train, opt.schema, "probe-train");
  const curio::Dataset test = load_for("--test", opt.test, opt.schema, "probe-test");
  if (!same_schema(*train.schema, *test.schema))
    throw curio::ConfigError("--test: its schema '" + test.schema->name +
                             "' has other concepts or states than --train's '" +
                             train.schema->name + "'; pass --schema to read both alike");

  const curio::PluginRegistry registry(curio::PluginRegistry::default_directories());
  const std::string cache = opt.cache_dir.empty()
                                ? (fs::path(curio::cache_directory()) / "features").string()
                                : opt.cache_dir;
  const curio::BoundPlugin bound = bind_vision(registry, opt.vision, probe_params(opt), cache);
  auto vis = bound.make_vision(opt.seed, *train.schema);
  const std::string& name = bound.name();

  const auto t0 = std::chrono::steady_clock::now();
  curio::call_plugin(name, "prepare", [&] { vis->prepare(train.view); });
  curio::call_plugin(name, "prepare", [&] { vis->prepare(test.view); });
  const double prepare_s = seconds_since(t0);

  const curio::TrainingRequest request = full_request(train, opt);
  const auto t1 = std::chrono::steady_clock::now();
  curio::call_plugin(name, "reset", [&] { vis->reset(opt.seed); });
  curio::call_plugin(name, "train", [&] { vis->train(request); });
  const double train_s = seconds_since(t1);

  std::ofstream misses;
  if (!opt.errors.empty()) {
    misses.open(opt.errors);
    if (!misses) throw curio::Error("--errors: cannot write '" + opt.errors + "'");
  }
  const Accuracy on_test = curio::call_plugin(
      name, "predict", [&] { return measure(*vis, test, misses.is_open() ? &misses : nullptr); });
  const Accuracy on_train =
      curio::call_plugin(name, "predict", [&] { return measure(*vis, train, nullptr); });
  spdlog::info("{}: features {:.2f} s, training {:.2f} s ({} examples, {} steps)", name, prepare_s,
               train_s, request.examples.size(), opt.steps);
  print_probe_lines(*train.schema, on_test, on_train);
  return 0;
}

struct FeaturesOptions {
  std::string vision;
  std::string data;
  std::string schema;
  std::string cache_dir;
  bool no_cache = false;
  int threads = 0;
  std::string log_level = "warn";
  std::vector<std::string> params;
};

/// Prepares one dataset with a plug-in and reports how long it took, as one JSON line.
int run_features(const FeaturesOptions& opt) {
  const curio::Dataset data = load_for("--data", opt.data, opt.schema, "features");
  const curio::PluginRegistry registry(curio::PluginRegistry::default_directories());
  YAML::Node params;
  params["threads"] = opt.threads;
  if (opt.no_cache) params["cache"] = false;
  add_params(params, opt.params);
  const std::string cache = opt.cache_dir.empty()
                                ? (fs::path(curio::cache_directory()) / "features").string()
                                : opt.cache_dir;
  const curio::BoundPlugin bound = bind_vision(registry, opt.vision, params, cache);
  auto vis = bound.make_vision(0, *data.schema);
  const auto t0 = std::chrono::steady_clock::now();
  curio::call_plugin(bound.name(), "prepare", [&] { vis->prepare(data.view); });
  const double s = seconds_since(t0);
  int boxes = 0;
  for (const auto& im : data.view.images) boxes += static_cast<int>(im.boxes.size());
  nlohmann::ordered_json j;
  j["vision"] = bound.name();
  j["images"] = data.size();
  j["boxes"] = boxes;
  j["seconds"] = s;
  j["images_per_second"] = s > 0 ? data.size() / s : 0.0;
  j["cached"] = !opt.no_cache;
  std::cout << j.dump() << "\n" << std::flush;
  return 0;
}

struct CropsOptions {
  std::vector<std::string> data;
  std::string out;
  int size = 32;
};

/// Every box of one or more datasets as a square crop (curio/vision/box_crops.hpp), in one
/// file a training script reads: "CURIOCROPS1\n", a JSON line {"count", "size",
/// "datasets"}, then count x size x size x 3 bytes (RGB). Only pixels and boxes go in:
/// no label is written, so a network trained on the file learns without supervision.
int run_crops(const CropsOptions& opt) {
  if (opt.size < 8 || opt.size > 256)
    throw curio::ConfigError("--size: expected 8..256, got " + std::to_string(opt.size));
  std::string pixels;
  nlohmann::ordered_json sources = nlohmann::ordered_json::array();
  long long count = 0;
  for (const std::string& dir : opt.data) {
    const curio::Dataset data = load_for("--data", dir, "", "crops");
    for (const auto& im : data.view.images) {
      const curio::vision::PixelImage image = curio::vision::read_image(im.image_path);
      for (const curio::Box& b : im.boxes) {
        const std::vector<uint8_t> c = curio::vision::square_box_crop(image, b, opt.size);
        pixels.append(reinterpret_cast<const char*>(c.data()), c.size());
        ++count;
      }
    }
    sources.push_back({{"directory", dir}, {"id", data.view.id}, {"images", data.size()}});
  }
  nlohmann::ordered_json header;
  header["count"] = count;
  header["size"] = opt.size;
  header["datasets"] = sources;
  curio::write_file_atomic(opt.out, "CURIOCROPS1\n" + header.dump() + "\n" + pixels);
  std::cout << header.dump() << "\n";
  return 0;
}

// The subcommands' options, each bound to the struct its run_* reads.
CLI::App* add_probe_command(CLI::App& app, ProbeOptions& probe) {
  CLI::App* probe_cmd = app.add_subcommand(
      "probe",
      "Trains a vision plug-in's classifiers on ALL true labels of the --train dataset (one "
      "request of --steps Adam steps), then prints one JSON line per concept with its accuracy "
      "on the --test dataset: {\"concept\": \"color\", \"accuracy\": 0.991, \"n\": 1234, "
      "\"train_accuracy\": ..., \"train_n\": ...}.");
  probe_cmd
      ->add_option("--vision", probe.vision,
                   "vision plug-in: a registry name (clevr_features, arid_features) or a "
                   "path to its .so")
      ->required();
  probe_cmd->add_option("--train", probe.train, "training dataset directory")->required();
  probe_cmd->add_option("--test", probe.test, "test dataset directory")->required();
  probe_cmd->add_option("--schema", probe.schema,
                        "attribute schema name or .yaml file (default: each scenes.json's)");
  probe_cmd->add_option("--steps", probe.steps, "Adam steps per concept")->capture_default_str();
  probe_cmd->add_option("--lr", probe.lr, "Adam learning rate")->capture_default_str();
  probe_cmd->add_option("--hidden", probe.hidden, "hidden units per concept head")
      ->capture_default_str();
  probe_cmd->add_option("--batch-size", probe.batch_size, "rows per step (0: full batch)")
      ->capture_default_str();
  probe_cmd->add_option("--seed", probe.seed, "seed of the heads' initialisation")
      ->capture_default_str()
      ->check(CLI::Validator([](std::string& v) { return curio::unsigned_problem(v); }, "UINT"));
  probe_cmd->add_option("--cache-dir", probe.cache_dir,
                        "feature cache directory (default: <curio cache>/features)");
  probe_cmd->add_flag("--no-cache", probe.no_cache, "neither read nor write the feature cache");
  probe_cmd->add_option("--param", probe.params,
                        "a plug-in parameter, key=value (repeatable; e.g. model=net.onnx)");
  probe_cmd->add_option("--errors", probe.errors,
                        "write every misclassified test object to this file (JSON lines)");
  probe_cmd->add_option("--log-level", probe.log_level, "debug, info, warn or error")
      ->capture_default_str();
  return probe_cmd;
}

CLI::App* add_features_command(CLI::App& app, FeaturesOptions& features) {
  CLI::App* features_cmd = app.add_subcommand(
      "features",
      "Computes (or loads from the cache) a vision plug-in's features of every box of a dataset "
      "and prints one JSON line with the time taken.");
  features_cmd->add_option("--vision", features.vision, "vision plug-in name or .so path")
      ->required();
  features_cmd->add_option("--data", features.data, "dataset directory")->required();
  features_cmd->add_option("--schema", features.schema, "attribute schema name or .yaml file");
  features_cmd->add_option("--cache-dir", features.cache_dir, "feature cache directory");
  features_cmd->add_flag("--no-cache", features.no_cache, "compute, neither read nor write");
  features_cmd->add_option("--param", features.params,
                           "a plug-in parameter, key=value (repeatable)");
  features_cmd->add_option("--threads", features.threads, "extraction threads (0: all cores)")
      ->capture_default_str();
  features_cmd->add_option("--log-level", features.log_level, "debug, info, warn or error")
      ->capture_default_str();
  return features_cmd;
}

CLI::App* add_crops_command(CLI::App& app, CropsOptions& crops) {
  CLI::App* crops_cmd = app.add_subcommand(
      "crops",
      "Writes every box of the --data datasets as a square RGB crop of --size pixels into one "
      "file (no labels), the input of scripts/vision/train_generic_cnn.py.");
  crops_cmd->add_option("--data", crops.data, "dataset directory (repeatable)")->required();
  crops_cmd->add_option("--size", crops.size, "side of each crop in pixels")->capture_default_str();
  crops_cmd->add_option("--out", crops.out, "output file")->required();
  return crops_cmd;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"curio-vision: measures visual-system plug-ins on curio datasets.", "curio-vision"};
  app.require_subcommand(1);

  ProbeOptions probe;
  CLI::App* probe_cmd = add_probe_command(app, probe);
  FeaturesOptions features;
  add_features_command(app, features);
  CropsOptions crops;
  CLI::App* crops_cmd = add_crops_command(app, crops);

  app.set_version_flag("--version", curio::version_line("curio-vision"));

  if (const int code = curio::parse_command_line(app, "curio-vision", argc, argv); code >= 0)
    return code;
  return curio::run_tool("curio-vision", [&] {
    if (crops_cmd->parsed()) return run_crops(crops);
    if (probe_cmd->parsed()) {
      curio::setup_logging(probe.log_level);
      return run_probe(probe);
    }
    curio::setup_logging(features.log_level);
    return run_features(features);
  });
}
