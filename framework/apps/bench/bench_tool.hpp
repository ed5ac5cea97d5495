// SPDX-License-Identifier: MIT
// apps/bench/bench_tool.hpp: the parts of curio-bench (docs/performance.md), private to the
// tool: its options, the measuring loop, the reference's stub dialog world, the plug-ins it
// loads, and one function per workload. curio_bench.cpp is its command line; the policy's
// workloads (A, B, D, R, P) are in bench_policy.cpp, the visual system's (C) in
// bench_vision.cpp, the over-smoothing diagnostic (S) in bench_smoothing.cpp and what the
// machine is (the first line) in bench_machine.cpp.
#pragma once

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <locale>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <CLI/CLI.hpp>
#include <curio/eigen.hpp>
#include <nlohmann/json.hpp>

#include <curio/beliefs.hpp>
#include <curio/engine/config/tool.hpp>
#include <curio/engine/data/dataset.hpp>
#include <curio/engine/host/plugin_host.hpp>
#include <curio/engine/host/plugin_loader.hpp>
#include <curio/engine/results/manifest.hpp>
#include <curio/engine/rollout/rollout.hpp>
#include <curio/nn/attribute_heads.hpp>
#include <curio/policy.hpp>
#include <curio/question.hpp>
#include <curio/rng.hpp>
#include <curio/schema.hpp>
#include <curio/version.hpp>

#ifndef CURIO_BENCH_CXX_FLAGS
#define CURIO_BENCH_CXX_FLAGS "unknown"
#endif

namespace curio_bench {

using Clock = std::chrono::steady_clock;
using json = nlohmann::ordered_json;

/// Milliseconds since `t0`.
double ms_since(Clock::time_point t0);
/// The median of `v` (the mean of the middle two for an even count).
double median(std::vector<double> v);

struct Options {
  std::vector<std::string> benches = {"A", "B", "C", "D"};
  std::vector<int> threads = {1};
  std::vector<int> ks = {7};
  std::vector<std::string> architectures = {"paper", "curio"};
  int rounds = 50;
  int episodes_a = 40, episodes_b = 20, warm = 2;
  std::vector<int> ns = {75, 375, 750};
  int d = 128, h = 64, steps = 50, reps_c = 11;
  int rounds_d = 20000, reps_d = 5;
  double max_other = 0.2;
  int tries = 6;
  bool quick = false;
  std::vector<std::string> checkpoints;   ///< S: paper-network checkpoints to measure
  std::string data;                       ///< S: a dataset whose images it plays instead of stubs
  std::string vision = "clevr_features";  ///< S on --data: the visual system
  std::vector<std::string> vision_params;
  int s_images = 50;
  /// P: the Python policy timed beside the C++ Entropy plug-in, FILE:CLASS.
  std::string python_policy = std::string(CURIO_SOURCE_DIR) + "/examples/python/entropy.py:Entropy";
};

/// Runs `bench` until no more than max_other cores were busy with other work (pausing 10 s
/// between tries), and adds other_load and tries to its result (bench_machine.cpp).
json measured(const Options& o, const std::function<json()>& bench);
/// The first line: the machine, its load, the build's flags and the source's commit.
json env_line(const Options& o);

// ---- the dialog environment stub (the reference's, played by the engine's dialog) ----------

// The reference's attribute sizes: shape 3, color 6, material 2, size 2.
inline curio::AttributeSchema bench_schema() {
  curio::AttributeSchema s;
  s.name = "bench";
  const std::vector<std::pair<std::string, int>> concepts = {
      {"shape", 3}, {"color", 6}, {"material", 2}, {"size", 2}};
  for (const auto& [name, n] : concepts) {
    curio::Concept c;
    c.name = name;
    for (int i = 0; i < n; ++i) c.states.push_back(name + std::to_string(i));
    s.concepts.push_back(c);
  }
  s.noun = 0;
  return s;
}

// One image of K objects: random boxes in a unit image, random true states. The dialog is the
// engine's own (EpisodeDialog): the memory starts uniform (the stub's visual system is
// blind, and the visual system's beliefs enter the memory only as one-hot entries,
// docs/semantics.md), and a valid answer makes the target entry one-hot. The stub Oracle
// answers a target validly with probability 0.9, a reference with 0.8; the reward is the
// engine's, the gain in recall.
class StubWorld {
 public:
  StubWorld(const curio::AttributeSchema& schema, int k, curio::Rng& rng)
      : schema_(schema), vision_(schema) {
    image_.width = image_.height = 1;
    truth_.schema = std::make_shared<const curio::AttributeSchema>(schema);
    for (int i = 0; i < k; ++i) {
      const double x = 0.8 * rng.uniform(), y = 0.8 * rng.uniform();
      image_.boxes.push_back(
          {x, y, x + 0.05 + 0.15 * rng.uniform(), y + 0.05 + 0.15 * rng.uniform()});
      curio::SceneObject object;
      for (const curio::Concept& c : schema.concepts) object.states.push_back(rng.below(c.size()));
      truth_.objects.push_back(object);
    }
  }
  /// The agent of `policy` with the stub's blind visual system.
  curio::Agent agent(curio::Policy* policy, const std::string& name) {
    return {policy, &vision_, name, "uniform"};
  }
  /// A dialog of `rounds` rounds per image, never ending early (the reference's stub plays
  /// every round), over `images` images.
  static curio::RolloutOptions options(int rounds, bool training) {
    curio::RolloutOptions ro;
    ro.dialog.rounds = rounds;
    ro.dialog.dialog_end = curio::DialogEnd::budget;
    ro.dialog.training.enabled = false;
    ro.training_policy = training;
    return ro;
  }
  void begin_image(curio::EpisodeDialog& dialog) const { dialog.begin_image(image_, &truth_, 0); }
  /// The round state of D, which times a policy's bookkeeping on `memory` outside any dialog:
  /// the stub's boxes, no question asked yet, no composer (the Entropy baseline uses none).
  curio::RoundState bookkeeping_state(const curio::GraphMemory& memory, int budget) const {
    curio::RoundState s;
    s.memory = &memory;
    s.boxes = &image_.boxes;
    s.image_width = image_.width;
    s.image_height = image_.height;
    s.budget = budget;
    return s;
  }
  /// The stub Oracle's reply to `c`.
  curio::Answer reply(const curio::QuestionChoice& c, curio::Rng& rng) const {
    const bool target_ok = rng.uniform() < 0.9;
    const bool reference_ok = c.reference >= 0 && rng.uniform() < 0.8;
    (void)reference_ok;  // the reference only matters to the stub's feature channels
    curio::Answer a;
    if (!target_ok) return a;  // invalid_question
    a.kind = curio::ReplyKind::answer;
    a.concept_index = c.concept_index;
    a.state =
        truth_.objects[static_cast<size_t>(c.target)].states[static_cast<size_t>(c.concept_index)];
    a.value =
        schema_.concepts[static_cast<size_t>(c.concept_index)].states[static_cast<size_t>(a.state)];
    return a;
  }
  /// One round: the dialog's policy chooses, the stub Oracle answers, f_o, the policy observes.
  curio::RoundRecord round(curio::EpisodeDialog& dialog, curio::Rng& rng) const {
    const curio::Question& q = dialog.ask();
    return dialog.answer(reply(q.choice, rng));
  }
  int objects() const { return static_cast<int>(image_.boxes.size()); }
  int concepts() const { return schema_.num_concepts(); }

 private:
  // Uniform beliefs: f_v leaves the memory uniform.
  class UniformVision final : public curio::VisualSystem {
   public:
    explicit UniformVision(const curio::AttributeSchema& schema) : schema_(schema) {}
    void configure(const curio::PluginConfig&, const curio::AttributeSchema&) override {}
    void prepare(const curio::DatasetRef&) override {}
    void reset(uint64_t) override {}
    void predict(const curio::ImageRef& image, curio::VisualGraph& out) override {
      out.resize(schema_, static_cast<int>(image.boxes.size()));
    }
    void train(const curio::TrainingRequest&) override {}

   private:
    const curio::AttributeSchema& schema_;
  };

  const curio::AttributeSchema& schema_;
  UniformVision vision_;
  curio::ImageRef image_;
  curio::Scene truth_;
};

// ---- plug-ins --------------------------------------------------------------------------------

class Plugins {
 public:
  Plugins() : registry_(curio::PluginRegistry::default_directories()) {}
  curio::PluginPtr<curio::Policy> policy(const std::string& type, const std::string& params_yaml,
                                         uint64_t seed) const {
    return bind(type, params_yaml).make_policy(seed);
  }
  /// The validated configuration, defaults filled in, that the plug-in would receive.
  curio::PluginConfig config(const std::string& type, const std::string& params_yaml,
                             uint64_t seed) const {
    return bind(type, params_yaml).config(seed);
  }
  /// A visual system or an Oracle bound as an experiment slot would be (S on real images).
  curio::BoundPlugin bind(curio::PluginKind kind, const std::string& type, const YAML::Node& params,
                          const std::string& cache_dir) const {
    curio::PluginSlot slot;
    slot.label = type;
    slot.type = type;
    slot.params = params;
    slot.file = "curio-bench";
    return curio::BoundPlugin(registry_, kind, slot, "--vision", ".", cache_dir);
  }

 private:
  curio::BoundPlugin bind(const std::string& type, const std::string& params_yaml) const {
    curio::PluginSlot slot;
    slot.label = type;
    slot.type = type;
    slot.params = YAML::Load(params_yaml);
    slot.file = "curio-bench";
    return curio::BoundPlugin(registry_, curio::PluginKind::policy, slot, "policy", ".", "");
  }

  curio::PluginRegistry registry_;
};

inline std::string learned_params(const std::string& arch, double epsilon) {
  std::ostringstream p;
  p.imbue(std::locale::classic());
  // The reference's network: 8 channels, every slot choosable, Adam at 1e-4, gamma 0.99.
  p << "{random_init: true, architecture: " << arch << ", spatial_inputs: false, mask: none, "
    << "learning_rate: 1.0e-4, gamma: 0.99, reward: recall, grad_clip: 0, epsilon: " << epsilon
    << "}";
  return p.str();
}

// ---- the workloads ------------------------------------------------------------------------

/// A: the learned policy's forward pass per round, with architecture `arch`, on K = k objects.
json bench_a(const Options& o, const Plugins& plugins, const std::string& arch, int k);
/// B: one A2C update over a T-round dialog, per round.
json bench_b(const Options& o, const Plugins& plugins, const std::string& arch, int k);
/// C: 50 full-batch Adam steps of the visual system's four heads on n examples.
json bench_c(const Options& o, int n, bool float_products);
/// D: the Entropy baseline's bookkeeping, rounds/s.
json bench_d(const Options& o, const Plugins& plugins, int k);
/// R: the engine's whole round with the Entropy baseline, rounds/s.
json bench_r(const Options& o, const Plugins& plugins, int k);
/// P: a Python policy's cost per round beside the C++ Entropy plug-in's.
json bench_p(const Options& o, const Plugins& plugins, int k);
/// S: how alike the paper network's graph convolutions make the objects (over-smoothing),
/// untrained (with or without self weights) or for `checkpoint`.
json bench_s(const Options& o, const Plugins& plugins, const std::string& checkpoint,
             bool self_weight, int k);

}  // namespace curio_bench
