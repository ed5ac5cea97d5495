// SPDX-License-Identifier: MIT
// The evaluation protocol and experiment runner (curio/engine/evaluation.hpp).
#include <curio/engine/evaluation.hpp>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <curio/engine/file_util.hpp>
#include <curio/engine/generate.hpp>
#include <curio/engine/plugin_host.hpp>
#include <curio/engine/pretrain.hpp>
#include <curio/engine/report.hpp>
#include <curio/engine/results.hpp>
#include <curio/engine/rollout.hpp>
#include <curio/version.hpp>

namespace curio {
namespace fs = std::filesystem;
namespace {

std::shared_ptr<spdlog::logger> engine_log() {
  auto l = spdlog::get("curio.engine");
  return l ? l : spdlog::default_logger();
}

struct Unit {
  int policy = 0, dataset = 0, fold = 0;
  uint64_t seed = 0;
  EpisodeLog log;
  std::string error;
  double seconds = 0.0;
};

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

std::string hms(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}

uint64_t name_hash(const std::string& s) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

std::string hostname() {
  char buf[256] = {0};
  ::gethostname(buf, sizeof buf - 1);
  return buf;
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

nlohmann::ordered_json yaml_to_json(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return nullptr;
  if (n.IsScalar()) return n.Scalar();
  if (n.IsSequence()) {
    nlohmann::ordered_json a = nlohmann::ordered_json::array();
    for (const auto& x : n) a.push_back(yaml_to_json(x));
    return a;
  }
  nlohmann::ordered_json o = nlohmann::ordered_json::object();
  for (const auto& kv : n) o[kv.first.Scalar()] = yaml_to_json(kv.second);
  return o;
}

nlohmann::ordered_json plugin_identity(const BoundPlugin& b, const std::string& label) {
  nlohmann::ordered_json j;
  j["label"] = label;
  j["name"] = b.plugin().name;
  j["kind"] = plugin_kind_name(b.plugin().kind);
  j["version"] = b.plugin().version;
  j["abi"] = b.plugin().abi_version;
  j["file"] = b.plugin().path;
  j["sha256"] = sha256_file(b.plugin().path);
  nlohmann::ordered_json params = nlohmann::ordered_json::object();
  for (const auto& [k, v] : b.config(0).values) params[k] = v.text;
  j["params"] = params;
  return j;
}

}  // namespace

// Part of every cached dataset's name: bump it whenever the renderer's pixels or the
// sampler's scenes change, so that stale caches are never reused.
constexpr const char* kRendererRevision = "r2";

std::string cache_directory() {
  if (const char* d = std::getenv("CURIO_CACHE_DIR"); d && *d) return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d) return (fs::path(d) / "curio").string();
  if (const char* d = std::getenv("HOME"); d && *d) return (fs::path(d) / ".cache" / "curio").string();
  return (fs::temp_directory_path() / "curio-cache").string();
}

Dataset materialize_dataset(const DatasetSpec& spec, bool require_images) {
  std::string dir = spec.path;
  if (dir.empty()) {
    const GenerateSpec& g = spec.generate;
    dir = (fs::path(cache_directory()) / "datasets" /
           (g.split + "-" + g.subset + "-n" + std::to_string(g.count) + "-s" +
            std::to_string(g.seed) + "-" + std::to_string(g.width) + "x" +
            std::to_string(g.height) + "-" + kRendererRevision))
              .string();
  }
  if (!fs::exists(fs::path(dir) / "scenes.json")) {
    if (!spec.has_generate)
      throw ConfigError(spec.where + ": dataset '" + spec.name + "': no scenes.json in '" + dir +
                        "'");
    engine_log()->info("dataset '{}': rendering {} {} images of the {} split into {}", spec.name,
                       spec.generate.count, spec.generate.subset, spec.generate.split, dir);
    generate_dataset(spec.generate, dir);
  }
  return load_dataset(dir, spec.schema, spec.name, require_images);
}

int run_experiment(const Experiment& e, const RunOptions& options) {
  const auto t_start = std::chrono::steady_clock::now();
  const std::string started = utc_now();
  const std::string cache = cache_directory();
  const PluginRegistry registry(PluginRegistry::default_directories());
  for (const auto& r : registry.rejected())
    engine_log()->debug("plug-in refused: {}: {}", r.path, r.reason);

  // Bind and validate every slot before any work, so that a bad file fails in a second.
  const std::string feature_cache = (fs::path(cache) / "features").string();
  BoundPlugin vision(registry, PluginKind::visual_system, e.vision, "vision", e.base_dir,
                     feature_cache);
  BoundPlugin oracle(registry, PluginKind::oracle, e.oracle, "oracle", e.base_dir, feature_cache);
  std::vector<BoundPlugin> policies;
  for (size_t i = 0; i < e.policies.size(); ++i)
    policies.emplace_back(registry, PluginKind::policy, e.policies[i],
                          "policies[" + std::to_string(i) + "]", e.base_dir, feature_cache);

  std::vector<Dataset> datasets;
  std::vector<int> images_per_fold;  // per dataset: the protocol's, or fitted to the data
  for (const auto& name : e.evaluate) {
    datasets.push_back(materialize_dataset(e.dataset(name), false));
    const Dataset& d = datasets.back();
    const int needed = e.protocol.folds * e.protocol.images_per_fold;
    images_per_fold.push_back(e.protocol.images_per_fold);
    if (d.size() < needed && e.protocol.fit_to_data && d.size() >= e.protocol.folds) {
      images_per_fold.back() = d.size() / e.protocol.folds;
      engine_log()->warn("dataset '{}' has {} images, fewer than {} folds x {}: {} images per fold",
                         name, d.size(), e.protocol.folds, e.protocol.images_per_fold,
                         images_per_fold.back());
    } else if (d.size() < needed)
      throw ConfigError(e.file + ": dataset '" + name + "' has " + std::to_string(d.size()) +
                        " images, but protocol needs " + std::to_string(e.protocol.folds) +
                        " folds x " + std::to_string(e.protocol.images_per_fold) +
                        " images; lower protocol.folds or protocol.images_per_fold, or set "
                        "protocol.fit_to_data: true");
  }

  // Check once that each plug-in configures, so a bad parameter is not reported per fold.
  for (const auto& d : datasets) vision.make_vision(0, *d.schema);
  oracle.make_oracle(0);
  for (const auto& p : policies) p.make_policy(0);

  // Ours-Partial: one pre-trained state per evaluated dataset (its schema), loaded at the
  // start of every fold of that dataset.
  std::vector<std::string> pretrained(datasets.size());
  if (e.pretrain.present) {
    const Dataset source = materialize_dataset(e.dataset(e.pretrain.dataset), false);
    for (size_t d = 0; d < datasets.size(); ++d) {
      const auto t0 = std::chrono::steady_clock::now();
      const uint64_t seed =
          Rng(e.seed).derive(name_hash("pretrain")).derive(name_hash(datasets[d].name)).next_u64();
      pretrained[d] = pretrain_vision(vision, source, *datasets[d].schema, e.pretrain, seed);
      engine_log()->info("vision pre-trained on the true labels of '{}' for '{}' ({} steps, {:.1f} s)",
                         source.name, datasets[d].name, e.pretrain.steps,
                         std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
  }

  std::vector<Unit> units;
  for (size_t p = 0; p < policies.size(); ++p)
    for (size_t d = 0; d < datasets.size(); ++d)
      for (int f = 0; f < e.protocol.folds; ++f) {
        Unit u;
        u.policy = static_cast<int>(p);
        u.dataset = static_cast<int>(d);
        u.fold = f;
        // The same seed for every policy on a (dataset, fold): paired comparisons start from
        // the same visual-system initialisation.
        u.seed = Rng(e.seed).derive(name_hash(datasets[d].name)).derive(f).next_u64();
        units.push_back(std::move(u));
      }

  RolloutOptions ro;
  ro.rounds = e.protocol.rounds;
  ro.stop_when_all_known = e.protocol.stop_when_all_known;
  ro.threshold_floor = e.protocol.threshold_floor;
  ro.training = e.training;
  ro.recognition_every = e.protocol.recognition_every;

  int threads = options.threads >= 0 ? options.threads : e.threads;
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min<int>(threads, static_cast<int>(units.size()));

  std::atomic<size_t> next{0};
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  auto worker = [&] {
    for (size_t i = next++; i < units.size(); i = next++) {
      Unit& u = units[i];
      const auto t0 = std::chrono::steady_clock::now();
      const Dataset& data = datasets[u.dataset];
      try {
        auto pol = policies[u.policy].make_policy(u.seed);
        auto vis = vision.make_vision(u.seed, *data.schema);
        auto ora = oracle.make_oracle(u.seed);
        call_plugin(vision.name(), "prepare", [&] { vis->prepare(data.view); });
        std::vector<int> fold_images, heldout;
        const int n = images_per_fold[static_cast<size_t>(u.dataset)];
        for (int j = 0; j < e.protocol.folds * n; ++j)
          (j / n == u.fold ? fold_images : heldout).push_back(j);
        Agent agent{pol.get(), vis.get(), ora.get(), policies[u.policy].name(), vision.name(),
                    oracle.name()};
        RolloutOptions fold_options = ro;
        fold_options.initial_vision_state = &pretrained[static_cast<size_t>(u.dataset)];
        u.log = run_episode(data, fold_images, agent, fold_options, u.seed, heldout);
      } catch (const std::exception& ex) {
        u.error = ex.what();
      }
      u.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const int finished = ++done;
      if (options.progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
        const double eta = elapsed / finished * (static_cast<double>(units.size()) - finished);
        if (u.error.empty()) {
          const FoldCurves c = curves_of(u.log, ro.rounds);
          engine_log()->info("[{}/{}] {} on {} fold {}: R@{} {:.1f} ({:.1f} s), ETA {}", finished,
                             units.size(), e.policies[u.policy].label, data.name, u.fold,
                             ro.rounds, 100 * recall_at(c, ro.rounds), u.seconds, hms(eta));
        } else {
          engine_log()->error("[{}/{}] {} on {} fold {} FAILED: {}", finished, units.size(),
                              e.policies[u.policy].label, data.name, u.fold, u.error);
        }
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();

  // Results, in a fixed order whatever the thread count.
  const fs::path out = fs::path(e.output_dir) / e.name;
  std::vector<SummaryEntry> entries;
  int failed_total = 0;
  for (size_t p = 0; p < policies.size(); ++p)
    for (size_t d = 0; d < datasets.size(); ++d) {
      std::vector<FoldCurves> folds;
      int failed = 0;
      const fs::path dir = out / label_directory(e.policies[p].label) / datasets[d].name;
      for (const Unit& u : units) {
        if (u.policy != static_cast<int>(p) || u.dataset != static_cast<int>(d)) continue;
        const fs::path error_file = dir / (fold_file_name(u.fold).substr(0, 7) + ".error");
        if (!u.error.empty()) {
          ++failed;
          write_file_atomic(error_file.string(), u.error + "\n");
          continue;
        }
        std::error_code ec;
        fs::remove(error_file, ec);
        write_file_atomic((dir / fold_file_name(u.fold)).string(),
                          fold_csv(u.log, u.fold, *datasets[d].schema));
        write_file_atomic((dir / recognition_file_name(u.fold)).string(),
                          recognition_csv(u.log, u.fold));
        folds.push_back(curves_of(u.log, ro.rounds));
      }
      failed_total += failed;
      auto s = summarize(e.policies[p].label, datasets[d].name, folds, e.protocol.recall_at, failed);
      entries.insert(entries.end(), s.begin(), s.end());
    }
  write_file_atomic((out / "summary.json").string(), summary_json(e.name, entries));
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  nlohmann::ordered_json m;
  m["schema_version"] = kResultsSchemaVersion;
  m["experiment"] = e.name;
  m["experiment_file"] = fs::absolute(e.file).lexically_normal().string();
  m["curio_version"] = CURIO_VERSION_STRING;
  m["plugin_abi"] = CURIO_PLUGIN_ABI_VERSION;
  m["seed"] = e.seed;
  m["threads"] = threads;
  m["host"] = hostname();
  m["cpu"] = cpu_model();
  m["started_utc"] = started;
  m["finished_utc"] = utc_now();
  m["wall_seconds"] = wall;
  m["config"] = yaml_to_json(e.resolved);
  m["plugins"]["vision"] = plugin_identity(vision, e.vision.type);
  m["plugins"]["oracle"] = plugin_identity(oracle, e.oracle.type);
  m["plugins"]["policies"] = nlohmann::ordered_json::array();
  for (size_t p = 0; p < policies.size(); ++p)
    m["plugins"]["policies"].push_back(plugin_identity(policies[p], e.policies[p].label));
  for (size_t i = 0; i < datasets.size(); ++i) {
    const Dataset& d = datasets[i];
    nlohmann::ordered_json j;
    j["name"] = d.name;
    j["directory"] = fs::absolute(d.directory).lexically_normal().string();
    j["schema"] = d.schema->name;
    j["images"] = d.size();
    j["images_per_fold"] = images_per_fold[i];
    j["scenes_fnv1a"] = d.content_hash;
    m["datasets"].push_back(j);
  }
  m["answer_kinds"] = {"answer", "ambiguous_question", "invalid_question"};
  m["failed_folds"] = failed_total;
  write_file_atomic((out / "manifest.json").string(), m.dump(2) + "\n");
  write_report(out.string(), ReportOptions{e.write_tables, e.write_plots});
  engine_log()->info("results in {} ({} folds, {} failed, {})", out.string(), units.size(),
                     failed_total, hms(wall));
  return failed_total;
}

}  // namespace curio
