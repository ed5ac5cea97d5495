// SPDX-License-Identifier: MIT
// curio-bench: times curio's compute-heavy workloads and prints one JSON object per line, with
// the workload definitions and field names of the PyTorch reference (docs/performance.md says
// how to run both side by side):
//   A  the policy's forward pass per dialog round (the learned plug-in's choose()), plus the
//      stub environment's step;
//   B  one advantage actor-critic update over a T-round dialog, per round;
//   C  50 full-batch Adam steps of the visual system's four attribute heads;
//   D  the Entropy baseline's bookkeeping, the reference's workload: its choose() on a round
//      state and f_o's update of the memory, nothing else, rounds/s;
//   R  (only when named) the engine's whole round with the Entropy baseline: choose(), the
//      composed question, the stub Oracle's reply, f_o and observe(), rounds/s;
//   P  (only when named) a Python policy's cost per round beside the C++ Entropy plug-in,
//      and a constant Python policy's: the cost of crossing into Python (docs/python.md).
// A, B, D and R run the real plug-ins, loaded with dlopen as curio-run loads them; A, B and R
// in the engine's own dialog (EpisodeDialog), so what is timed is what an experiment runs.
// One diagnostic is not a timing: S measures how alike the paper network's graph
// convolutions make the objects (over-smoothing), untrained or for a --checkpoint.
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

#include <curio/learned/learned_policy.hpp>  // the learned policy's networks (curio_learned), for S

#ifndef CURIO_BENCH_CXX_FLAGS
#define CURIO_BENCH_CXX_FLAGS "unknown"
#endif

namespace {

using Clock = std::chrono::steady_clock;
using json = nlohmann::ordered_json;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Busy CPU seconds of the whole machine (/proc/stat) and of this process, to tell how many
// cores OTHER processes used while a benchmark ran.
double machine_busy_s() {
  std::ifstream in("/proc/stat");
  std::string cpu;
  double v[8] = {};
  in >> cpu;
  for (double& x : v) in >> x;
  const double total = v[0] + v[1] + v[2] + v[5] + v[6] + v[7];  // all but idle, iowait
  return total / static_cast<double>(sysconf(_SC_CLK_TCK));
}
double process_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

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

// Runs `bench` until no more than max_other cores were busy with other work (pausing 10 s
// between tries), and adds other_load and tries to its result.
json measured(const Options& o, const std::function<json()>& bench) {
  json result;
  for (int i = 1; i <= o.tries; ++i) {
    const auto w0 = Clock::now();
    const double b0 = machine_busy_s(), p0 = process_cpu_s();
    result = bench();
    const double wall = ms_since(w0) / 1e3;
    const double other = std::max(0.0, (machine_busy_s() - b0) - (process_cpu_s() - p0)) / wall;
    result["other_load"] = std::round(other * 100) / 100;
    result["tries"] = i;
    if (other <= o.max_other || i == o.tries) break;
    std::this_thread::sleep_for(std::chrono::seconds(10));
  }
  return result;
}

// ---- the dialog environment stub (the reference's, played by the engine's dialog) ----------

// The reference's attribute sizes: shape 3, color 6, material 2, size 2.
curio::AttributeSchema bench_schema() {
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

std::string learned_params(const std::string& arch, double epsilon) {
  std::ostringstream p;
  p.imbue(std::locale::classic());
  // The reference's network: 8 channels, every slot choosable, Adam at 1e-4, gamma 0.99.
  p << "{random_init: true, architecture: " << arch << ", spatial_inputs: false, mask: none, "
    << "learning_rate: 1.0e-4, gamma: 0.99, reward: recall, grad_clip: 0, epsilon: " << epsilon
    << "}";
  return p.str();
}

// ---- A: the policy's forward pass per round --------------------------------------------------

json bench_a(const Options& o, const Plugins& plugins, const std::string& arch, int k) {
  const curio::AttributeSchema schema = bench_schema();
  curio::Rng env_rng(1), policy_rng(2);
  StubWorld world(schema, k, env_rng);
  auto policy = plugins.policy("learned", learned_params(arch, 0.0), 3);
  const curio::Agent agent = world.agent(policy.get(), "learned");
  const curio::RolloutOptions ro = StubWorld::options(o.rounds, false);
  std::vector<double> t_policy, t_round;
  for (int ep = 0; ep < o.warm + o.episodes_a; ++ep) {
    curio::EpisodeDialog dialog(schema, agent, ro, 1, static_cast<uint64_t>(ep));
    world.begin_image(dialog);
    while (!dialog.done()) {
      // The policy chooses here, outside the dialog, so that its forward pass is timed alone.
      const auto t0 = Clock::now();
      const curio::QuestionChoice c = policy->choose(dialog.state(), policy_rng);
      const double ms_policy = ms_since(t0);
      dialog.answer(world.reply(dialog.ask(c).choice, env_rng));
      if (ep >= o.warm) {
        t_policy.push_back(ms_policy);
        t_round.push_back(ms_since(t0));
      }
    }
    dialog.end_episode();
  }
  return {{"bench", "A"},
          {"arch", arch},
          {"K", k},
          {"T", o.rounds},
          {"policy_ms_per_round", median(t_policy)},
          {"round_with_env_ms", median(t_round)},
          {"n_rounds", t_policy.size()},
          {"action", "argmax"}};
}

// ---- B: one A2C update over a T-round dialog -------------------------------------------------

json bench_b(const Options& o, const Plugins& plugins, const std::string& arch, int k) {
  const curio::AttributeSchema schema = bench_schema();
  curio::Rng env_rng(1);
  StubWorld world(schema, k, env_rng);
  auto policy = plugins.policy("learned", learned_params(arch, 0.1), 3);
  const curio::Agent agent = world.agent(policy.get(), "learned");
  const curio::RolloutOptions ro = StubWorld::options(o.rounds, true);
  std::vector<double> total, forward, backward;
  for (int ep = 0; ep < o.warm + o.episodes_b; ++ep) {
    const auto t0 = Clock::now();
    curio::EpisodeDialog dialog(schema, agent, ro, 1, static_cast<uint64_t>(ep));
    world.begin_image(dialog);
    for (int t = 1; t < o.rounds; ++t) world.round(dialog, env_rng);
    const curio::Answer last = world.reply(dialog.ask().choice, env_rng);
    const double ms_forward = ms_since(t0);
    // The last observe() closes the dialog: the loss and its backward pass through time;
    // end_episode() takes the Adam step.
    dialog.answer(last);
    dialog.end_episode();
    const double ms_total = ms_since(t0);
    if (ep >= o.warm) {
      total.push_back(ms_total / o.rounds);
      forward.push_back(ms_forward / o.rounds);
      backward.push_back((ms_total - ms_forward) / o.rounds);
    }
  }
  return {{"bench", "B"},
          {"arch", arch},
          {"K", k},
          {"T", o.rounds},
          {"update_ms_per_round", median(total)},
          {"fwd_ms_per_round", median(forward)},
          {"bwd_adam_ms_per_round", median(backward)},
          {"episode_ms", median(total) * o.rounds},
          {"n_episodes", total.size()}};
}

// ---- C: the visual system's update -----------------------------------------------------------

json bench_c(const Options& o, int n, bool float_products) {
  curio::Rng rng(static_cast<uint64_t>(n));
  curio::nn::Matrix x(n, o.d);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = rng.normal();
  const std::vector<int> states = {3, 6, 2, 2};
  std::vector<std::vector<int>> labels(states.size());
  for (size_t c = 0; c < states.size(); ++c)
    for (int r = 0; r < n; ++r) labels[c].push_back(rng.below(states[c]));
  curio::nn::HeadsOptions options;
  options.hidden = o.h;
  options.float_products = float_products;
  std::vector<double> times;
  for (int rep = 0; rep <= o.reps_c; ++rep) {  // rep 0 warms up
    curio::nn::AttributeHeads heads(o.d, states, options);
    heads.reset(static_cast<uint64_t>(rep) + 5);  // fresh weights and Adam state
    const auto t0 = Clock::now();
    heads.train(x, labels, {true, true, true, true}, o.steps, 1e-4);
    if (rep > 0) times.push_back(ms_since(t0));
  }
  const double ms = median(times);
  return {{"bench", "C"},
          {"N", n},
          {"D", o.d},
          {"H", o.h},
          {"float_products", float_products},
          {"ms_per_50_steps", ms * 50 / o.steps},
          {"ms_per_step", ms / o.steps},
          {"n_reps", o.reps_c}};
}

// ---- D: the Entropy baseline's bookkeeping ---------------------------------------------------

// Microseconds per round of the stub's dialogs with `policy`: its choose(), the composed
// question, the stub Oracle, f_o and observe(), a new image every T rounds.
double us_per_round(curio::Policy& policy, const Options& o, int k) {
  const curio::AttributeSchema schema = bench_schema();
  curio::Rng env_rng(1);
  StubWorld world(schema, k, env_rng);
  const curio::Agent agent = world.agent(&policy, "bench");
  const curio::RolloutOptions ro = StubWorld::options(o.rounds, false);
  std::vector<double> rates;
  for (int rep = 0; rep <= o.reps_d; ++rep) {
    curio::EpisodeDialog dialog(schema, agent, ro, o.rounds_d / o.rounds + 1, 3);
    const auto t0 = Clock::now();
    for (int r = 0; r < o.rounds_d; ++r) {
      if (r % o.rounds == 0) world.begin_image(dialog);
      world.round(dialog, env_rng);
    }
    if (rep > 0) rates.push_back(o.rounds_d / (ms_since(t0) / 1e3));
  }
  return 1e6 / median(rates);
}

json bench_r(const Options& o, const Plugins& plugins, int k) {
  auto policy = plugins.policy("entropy", "{}", 3);
  const double us = us_per_round(*policy, o, k);
  return {{"bench", "R"},       {"K", k},
          {"T", o.rounds},      {"rounds_per_s", 1e6 / us},
          {"us_per_round", us}, {"n_reps", o.reps_d}};
}

// The reference's D times the entropies, the argmax and the one-hot update alone, so D times
// the entropy plug-in's choose() and GraphMemory::apply_answer on the stub's image and no
// more: no question is worded and no Oracle asked (R has the whole round). The memory is
// reset every T rounds inside the timer, as the reference's is.
json bench_d(const Options& o, const Plugins& plugins, int k) {
  const curio::AttributeSchema schema = bench_schema();
  curio::Rng env_rng(1), policy_rng(2);
  StubWorld world(schema, k, env_rng);
  auto policy = plugins.policy("entropy", "{}", 3);
  curio::GraphMemory memory;
  curio::RoundState state = world.bookkeeping_state(memory, o.rounds);
  std::vector<double> rates;
  for (int rep = 0; rep <= o.reps_d; ++rep) {
    const auto t0 = Clock::now();
    for (int r = 0; r < o.rounds_d; ++r) {
      if (r % o.rounds == 0) {
        memory.reset(schema, k);
        policy->begin_image(k, schema.num_concepts());
      }
      state.round = r % o.rounds + 1;
      const curio::QuestionChoice c = policy->choose(state, policy_rng);
      const curio::Answer a = world.reply(c, env_rng);
      if (a.kind == curio::ReplyKind::answer)
        memory.apply_answer(c.target, a.concept_index, a.state);
    }
    if (rep > 0) rates.push_back(o.rounds_d / (ms_since(t0) / 1e3));
  }
  const double r = median(rates);
  return {{"bench", "D"},
          {"K", k},
          {"T", o.rounds},
          {"rounds_per_s", r},
          {"us_per_round", 1e6 / r},
          {"n_reps", o.reps_d}};
}

// ---- P: a Python policy beside the C++ Entropy plug-in ---------------------------------------

json bench_p(const Options& o, const Plugins& plugins, int k) {
  const auto python = [&](const std::string& spec) {
    const size_t colon = spec.rfind(':');
    if (colon == std::string::npos)
      throw curio::Error("--python-policy '" + spec + "': expected FILE:CLASS");
    return plugins.policy(
        "python", "{file: '" + spec.substr(0, colon) + "', class: " + spec.substr(colon + 1) + "}",
        3);
  };
  auto cpp = plugins.policy("entropy", "{}", 3);
  auto py = python(o.python_policy);
  auto constant =
      python(std::string(CURIO_SOURCE_DIR) + "/bench/python/constant_policy.py:Constant");
  const double cpp_us = us_per_round(*cpp, o, k), py_us = us_per_round(*py, o, k);
  const double constant_us = us_per_round(*constant, o, k);
  return {{"bench", "P"},
          {"K", k},
          {"T", o.rounds},
          {"python_policy", o.python_policy},
          {"cpp_entropy_ms_per_round", cpp_us / 1e3},
          {"python_ms_per_round", py_us / 1e3},
          {"python_constant_ms_per_round", constant_us / 1e3},
          {"python_minus_cpp_us_per_round", py_us - cpp_us},
          {"crossing_us_per_round", constant_us},
          {"n_reps", o.reps_d}};
}

// ---- S: over-smoothing of the paper network -------------------------------------------------

// Mean cosine similarity, over concepts and object pairs, of the concept blocks of `m`'s rows
// (K x (C d)): 1 when every object carries the same vector for a concept.
double object_similarity(const curio::nn::Matrix& m, int concepts) {
  const Eigen::Index k = m.rows(), d = m.cols() / concepts;
  double sum = 0.0;
  int n = 0;
  for (int a = 0; a < concepts; ++a)
    for (Eigen::Index i = 0; i < k; ++i)
      for (Eigen::Index j = i + 1; j < k; ++j) {
        const curio::nn::Vector x = m.block(i, a * d, 1, d).transpose();
        const curio::nn::Vector y = m.block(j, a * d, 1, d).transpose();
        const double nx = x.norm(), ny = y.norm();
        if (nx == 0 || ny == 0) continue;  // a dead (all-zero ReLU) node has no direction
        sum += x.dot(y) / (nx * ny);
        ++n;
      }
  return n ? sum / n : 0.0;
}

// S: the greedy paper network's similarities, read right after each choice. On real dialogs
// it plays run_episode on the first --S-images images of --data (its own visual system
// learning as in an evaluation fold).
class RecordingPolicy final : public curio::Policy {
 public:
  RecordingPolicy(curio::learned::LearnedPolicy& inner, curio::learned::PaperNet& net, int concepts)
      : inner_(inner), net_(net), concepts_(concepts) {}
  curio::PolicyTraits traits() const override { return inner_.traits(); }
  void begin_episode(const curio::EpisodeInfo& e) override { inner_.begin_episode(e); }
  void begin_image(int k, int c) override { inner_.begin_image(k, c); }
  curio::QuestionChoice choose(const curio::RoundState& s, curio::Rng& rng) override {
    const curio::QuestionChoice c = inner_.choose(s, rng);
    const curio::learned::PaperRound& r = net_.round(net_.rounds() - 1);
    if (r.lstm.h.rows() > 1) {  // one object has no pair to compare
      h.push_back(object_similarity(r.lstm.h, concepts_));
      c1.push_back(object_similarity(r.t1.out, concepts_));
      c2.push_back(object_similarity(r.t2.out, concepts_));
      double e = 0.0;
      for (int q = 0; q < r.pi.size(); ++q)
        if (r.pi(q) > 0) e -= r.pi(q) * std::log(r.pi(q));
      ent.push_back(e / std::log(static_cast<double>(r.pi.size())));
    }
    return c;
  }
  void observe(const curio::RoundOutcome& o) override { inner_.observe(o); }
  void end_episode() override { inner_.end_episode(); }
  std::vector<double> h, c1, c2, ent;

 private:
  curio::learned::LearnedPolicy& inner_;
  curio::learned::PaperNet& net_;
  int concepts_;
};

json bench_s_on_images(const Options& o, const Plugins& plugins,
                       curio::learned::LearnedPolicy& policy, curio::learned::PaperNet& net) {
  const curio::Dataset data = curio::load_dataset(o.data, "", "bench-s", true);
  YAML::Node vparams = YAML::Load("{}");
  for (const std::string& kv : o.vision_params) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw curio::ConfigError("--vision-param " + kv + ": expected key=value");
    vparams[kv.substr(0, eq)] = YAML::Load(kv.substr(eq + 1));
  }
  const std::string cache = (std::filesystem::path(curio::cache_directory()) / "features").string();
  const curio::BoundPlugin vb =
      plugins.bind(curio::PluginKind::visual_system, o.vision, vparams, cache);
  const curio::BoundPlugin ob =
      plugins.bind(curio::PluginKind::oracle, "clevr", YAML::Load("{}"), cache);
  auto vision = vb.make_vision(1, *data.schema);
  auto oracle = ob.make_oracle(1);
  curio::call_plugin(vb.name(), "prepare", [&] { vision->prepare(data.view); });
  RecordingPolicy rec(policy, net, data.schema->num_concepts());
  const curio::Agent agent{&rec, vision.get(), "learned", vb.name()};
  const curio::Environment env{&data, oracle.get(), ob.name()};
  std::vector<int> images;
  for (int i = 0; i < std::min(o.s_images, data.size()); ++i) images.push_back(i);
  curio::RolloutOptions ro;
  ro.dialog.rounds = o.rounds;
  curio::run_episode(env, images, agent, ro, 2018);
  return {{"bench", "S"},
          {"data", o.data},
          {"vision", vb.name()},
          {"images", images.size()},
          {"cos_lstm", median(rec.h)},
          {"cos_conv1", median(rec.c1)},
          {"cos_conv2", median(rec.c2)},
          {"target_entropy", median(rec.ent)},
          {"n_rounds", rec.h.size()}};
}

// The paper network, untrained (with or without self weights) or from `checkpoint`, whose
// architecture code (0 curio, 1 paper, 2 paper with self weights) then decides `self_weight`.
std::unique_ptr<curio::learned::LearnedPolicy> paper_policy(const Plugins& plugins,
                                                            const std::string& checkpoint,
                                                            bool& self_weight) {
  const auto paper_config = [&](bool sw) {
    return plugins.config("learned",
                          std::string("{random_init: true, architecture: paper, "
                                      "spatial_inputs: false, self_weight: ") +
                              (sw ? "true}" : "false}"),
                          3);
  };
  std::string bytes;
  if (!checkpoint.empty()) {
    std::ifstream in(checkpoint, std::ios::binary);
    if (!in) throw curio::Error("--checkpoint: cannot read '" + checkpoint + "'");
    std::ostringstream b;
    b << in.rdbuf();
    bytes = b.str();
    curio::learned::LearnedPolicy probe;
    for (const bool sw : {false, true}) {
      probe.configure(paper_config(sw));
      try {
        probe.load_state(bytes);
        self_weight = sw;
        break;
      } catch (const curio::Error& e) {
        if (sw) throw curio::Error(checkpoint + ": not a paper-network checkpoint: " + e.what());
      }
    }
  }
  auto policy = std::make_unique<curio::learned::LearnedPolicy>();
  policy->configure(paper_config(self_weight));
  if (!bytes.empty()) policy->load_state(bytes);
  return policy;
}

// Greedy dialogs on the stub environment, a fresh image each.
json bench_s_on_stub(const Options& o, RecordingPolicy& rec, int k) {
  const curio::AttributeSchema schema = bench_schema();
  curio::Rng env_rng(1);
  const curio::RolloutOptions ro = StubWorld::options(o.rounds, false);
  for (int ep = 0; ep < o.episodes_a; ++ep) {
    StubWorld world(schema, k, env_rng);
    const curio::Agent agent = world.agent(&rec, "learned");
    curio::EpisodeDialog dialog(schema, agent, ro, 1, static_cast<uint64_t>(ep));
    world.begin_image(dialog);
    while (!dialog.done()) world.round(dialog, env_rng);
    dialog.end_episode();
  }
  return {{"bench", "S"},
          {"K", k},
          {"cos_lstm", median(rec.h)},
          {"cos_conv1", median(rec.c1)},
          {"cos_conv2", median(rec.c2)},
          {"target_entropy", median(rec.ent)},
          {"n_rounds", rec.h.size()}};
}

// Per round the similarity of the objects' LSTM states and of the target branch's two
// convolution outputs, and the normalised entropy of the target distribution (1: the
// network cannot tell the entries apart); on the stub, or on --data's images.
json bench_s(const Options& o, const Plugins& plugins, const std::string& checkpoint,
             bool self_weight, int k) {
  const auto policy = paper_policy(plugins, checkpoint, self_weight);
  auto& net = dynamic_cast<curio::learned::PaperNet&>(policy->net());
  const json head = {{"bench", "S"},
                     {"checkpoint", checkpoint.empty() ? "untrained" : checkpoint},
                     {"self_weight", self_weight}};
  json j;
  if (o.data.empty()) {
    RecordingPolicy rec(*policy, net, bench_schema().num_concepts());
    j = bench_s_on_stub(o, rec, k);
  } else {
    j = bench_s_on_images(o, plugins, *policy, net);
  }
  json out = head;  // the fields in their old order: bench, checkpoint, self_weight, then the rest
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "bench") out[it.key()] = it.value();
  return out;
}

json env_line(const Options& o) {
  const curio::SourceState src = curio::source_state();
  double load = 0.0;
  getloadavg(&load, 1);
  return {
      {"bench", "env"},
      {"curio", CURIO_VERSION_STRING},
      {"commit", src.known ? src.commit : "unknown"},
      {"tree_clean", src.clean},
      {"compiler", __VERSION__},
      {"cxx_flags", CURIO_BENCH_CXX_FLAGS},
      {"eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) +
                    "." + std::to_string(EIGEN_MINOR_VERSION)},
      {"eigen_simd", Eigen::SimdInstructionSetsInUse()},
      {"cpu", curio::cpu_model()},
      {"nproc", std::thread::hardware_concurrency()},
      {"loadavg", load},
      {"threads", o.threads}};
}

/// The command line's options, into `o`.
void add_options(CLI::App& app, Options& o) {
  app.add_option("--bench", o.benches,
                 "workloads to run (A B C D; R, the engine's whole round, S, the "
                 "over-smoothing diagnostic, and P, a Python policy beside the C++ Entropy "
                 "plug-in, only when named)")
      ->check(CLI::IsMember({"A", "B", "C", "D", "R", "S", "P"}));
  app.add_option("--python-policy", o.python_policy,
                 "P: the Python policy, FILE:CLASS (the python plug-in's file and class)")
      ->capture_default_str();
  app.add_option("--checkpoint", o.checkpoints,
                 "S: paper-network checkpoints to measure besides the untrained networks")
      ->check(CLI::ExistingFile);
  app.add_option("--data", o.data,
                 "S: play real dialogs on this dataset's first --S-images images (e.g. the "
                 "Standard val split) instead of stub images")
      ->check(CLI::ExistingDirectory);
  app.add_option("--vision", o.vision, "S with --data: the visual system plug-in")
      ->capture_default_str();
  app.add_option("--vision-param", o.vision_params, "S with --data: a vision parameter key=value");
  app.add_option("--S-images", o.s_images, "S with --data: images played (one episode)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--threads", o.threads,
                 "thread counts to report; curio's kernels run on one thread each (curio-run "
                 "and curio-train parallelise across folds and episodes), so only 1 is timed")
      ->check(CLI::PositiveNumber);
  app.add_option("--K", o.ks, "objects per image (A, B, D, R, P, S)")->check(CLI::Range(1, 64));
  app.add_option("--arch", o.architectures, "policy networks for A and B (paper curio)")
      ->check(CLI::IsMember({"paper", "curio"}));
  app.add_option("--T", o.rounds, "dialog rounds")->check(CLI::Range(1, 10000));
  app.add_option("--episodes-A", o.episodes_a, "timed dialogs of A")->check(CLI::PositiveNumber);
  app.add_option("--episodes-B", o.episodes_b, "timed updates of B")->check(CLI::PositiveNumber);
  app.add_option("--N", o.ns, "labelled objects for C")->check(CLI::Range(1, 1000000));
  app.add_option("--D", o.d, "feature width for C")->check(CLI::Range(1, 100000));
  app.add_option("--H", o.h, "hidden width for C")->check(CLI::Range(1, 100000));
  app.add_option("--steps", o.steps, "Adam steps per repetition of C")->check(CLI::PositiveNumber);
  app.add_option("--reps-C", o.reps_c, "timed repetitions of C")->check(CLI::PositiveNumber);
  app.add_option("--rounds-D", o.rounds_d, "rounds per repetition of D")
      ->check(CLI::PositiveNumber);
  app.add_option("--reps-D", o.reps_d, "timed repetitions of D")->check(CLI::PositiveNumber);
  app.add_option("--max-other", o.max_other,
                 "rerun a benchmark (after 10 s) while other processes used more cores than this");
  app.add_option("--tries", o.tries, "most runs of one benchmark")->check(CLI::PositiveNumber);
  app.add_flag("--quick", o.quick, "a smoke test: few repetitions");
}

/// Every benchmark `o` names, one JSON line each, after the machine's line.
void run_benches(const Options& o) {
  curio::setup_logging("warn");
  const auto emit = [](const json& j) {
    std::printf("%s\n", j.dump().c_str());
    std::fflush(stdout);
  };
  emit(env_line(o));
  const Plugins plugins;
  const auto wants = [&](const char* b) {
    return std::find(o.benches.begin(), o.benches.end(), b) != o.benches.end();
  };
  for (const int threads : o.threads) {
    if (threads != 1) {
      emit({{"bench", "note"},
            {"threads", threads},
            {"text", "not timed: curio's kernels are single-threaded"}});
      continue;
    }
    const auto tagged = [&](json j) {
      json out = {{"bench", j["bench"]}, {"threads", 1}};
      for (auto it = j.begin(); it != j.end(); ++it)
        if (it.key() != "bench") out[it.key()] = it.value();
      return out;
    };
    for (const int k : o.ks)
      for (const std::string& arch : o.architectures) {
        if (wants("A")) emit(tagged(measured(o, [&] { return bench_a(o, plugins, arch, k); })));
        if (wants("B")) emit(tagged(measured(o, [&] { return bench_b(o, plugins, arch, k); })));
      }
    if (wants("C"))
      for (const int n : o.ns)
        for (const bool f : {false, true})
          emit(tagged(measured(o, [&] { return bench_c(o, n, f); })));
    if (wants("D"))
      for (const int k : o.ks) emit(tagged(measured(o, [&] { return bench_d(o, plugins, k); })));
    if (wants("R"))
      for (const int k : o.ks) emit(tagged(measured(o, [&] { return bench_r(o, plugins, k); })));
    if (wants("P"))
      for (const int k : o.ks) emit(tagged(measured(o, [&] { return bench_p(o, plugins, k); })));
    if (wants("S"))
      for (const int k : o.ks) {
        emit(tagged(bench_s(o, plugins, "", false, k)));
        emit(tagged(bench_s(o, plugins, "", true, k)));
        for (const std::string& ckpt : o.checkpoints)
          emit(tagged(bench_s(o, plugins, ckpt, false, k)));
      }
  }
}

}  // namespace

int main(int argc, char** argv) {
  return curio::run_tool("curio-bench", [&] {
    Options o;
    CLI::App app{
        "curio-bench: times curio's compute-heavy workloads (A policy forward per round, B A2C "
        "update per round, C 50 Adam steps of the attribute heads, D Entropy bookkeeping) and "
        "prints one JSON object per line, in the PyTorch reference's field names "
        "(docs/performance.md).",
        "curio-bench"};
    app.footer("Example: curio-bench --bench A B --K 7 --quick");
    add_options(app, o);
    app.set_version_flag("--version", curio::version_line("curio-bench"));
    // The whole benchmark takes minutes: it runs only when asked for by some option.
    if (argc <= 1) {
      std::printf("%s", app.help().c_str());
      return 0;
    }
    if (const int code = curio::parse_command_line(app, "curio-bench", argc, argv); code >= 0)
      return code;
    if (o.quick) {
      o.episodes_a = o.episodes_b = 2;
      o.reps_c = o.reps_d = 1;
      o.rounds_d = 500;
      o.warm = 1;
    }
    run_benches(o);
    return 0;
  });
}
