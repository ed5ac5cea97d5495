// SPDX-License-Identifier: MIT
// curio-bench: the over-smoothing diagnostic S (apps/bench/bench_tool.hpp).
#include "bench_tool.hpp"

#include <curio/learned/checkpoint.hpp>  // the paper network and its internals (curio_learned)
#include <curio/learned/network_view.hpp>

namespace curio_bench {

namespace {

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

// S: the greedy paper network's similarities, read right after each choice. It plays as the
// `learned` plug-in plays at test (NetworkView's inputs, greedy_action), on the network itself
// so that its rounds can be read. On real dialogs it plays run_episode on the first
// --S-images images of --data (its own visual system learning as in an evaluation fold).
class RecordingPolicy final : public curio::Policy {
 public:
  RecordingPolicy(curio::learned::PaperNet& net, int concepts) : net_(net), concepts_(concepts) {}
  curio::PolicyTraits traits() const override { return {true, false, false}; }  // plays only
  void begin_image(int, int) override { open_ = false; }
  curio::QuestionChoice choose(const curio::RoundState& s, curio::Rng&) override {
    if (!open_) view_.begin_image(net_, s, false);
    open_ = true;
    curio::learned::RoundOutputs& out = view_.forward_target(net_, *s.memory);
    const int k = view_.objects(), c = view_.concepts();
    out.action = curio::learned::greedy_action(net_, out, k, c);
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
    return {out.action.slot / c, out.action.slot % c, out.action.reference};
  }
  void observe(const curio::RoundOutcome& o) override {
    view_.observe(net_.round(net_.rounds() - 1).action, o.answer != nullptr && o.answer->valid());
    if (o.dialog_over) open_ = false;
  }
  std::vector<double> h, c1, c2, ent;

 private:
  curio::learned::PaperNet& net_;
  curio::learned::NetworkView view_;
  bool open_ = false;
  int concepts_;
};

json bench_s_on_images(const Options& o, const Plugins& plugins, curio::learned::PaperNet& net) {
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
  RecordingPolicy rec(net, data.schema->num_concepts());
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

// The paper network as the `learned` plug-in builds it (seed 3), untrained (with or without
// self weights) or from `checkpoint`, whose architecture code (0 curio, 1 paper, 2 paper with
// self weights) then decides `self_weight`.
curio::learned::TrainedState paper_network(const std::string& checkpoint, bool& self_weight) {
  const auto paper_state = [](bool sw) {
    curio::learned::NetConfig c;
    c.architecture = curio::learned::Architecture::kPaper;
    c.spatial_inputs = false;
    c.self_weight = sw;
    return curio::learned::initial_state(c, 3);
  };
  if (checkpoint.empty()) return paper_state(self_weight);
  std::ifstream in(checkpoint, std::ios::binary);
  if (!in) throw curio::Error("--checkpoint: cannot read '" + checkpoint + "'");
  std::ostringstream b;
  b << in.rdbuf();
  for (const bool sw : {false, true}) {
    curio::learned::TrainedState s = paper_state(sw);
    try {
      curio::learned::load_checkpoint(b.str(), s);
      self_weight = sw;
      return s;
    } catch (const curio::Error& e) {
      if (sw) throw curio::Error(checkpoint + ": not a paper-network checkpoint: " + e.what());
    }
  }
  return {};  // not reached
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

}  // namespace

// Per round the similarity of the objects' LSTM states and of the target branch's two
// convolution outputs, and the normalised entropy of the target distribution (1: the
// network cannot tell the entries apart); on the stub, or on --data's images.
json bench_s(const Options& o, const Plugins& plugins, const std::string& checkpoint,
             bool self_weight, int k) {
  const curio::learned::TrainedState state = paper_network(checkpoint, self_weight);
  auto& net = dynamic_cast<curio::learned::PaperNet&>(*state.net);
  const json head = {{"bench", "S"},
                     {"checkpoint", checkpoint.empty() ? "untrained" : checkpoint},
                     {"self_weight", self_weight}};
  json j;
  if (o.data.empty()) {
    RecordingPolicy rec(net, bench_schema().num_concepts());
    j = bench_s_on_stub(o, rec, k);
  } else {
    j = bench_s_on_images(o, plugins, net);
  }
  json out = head;  // the fields in their old order: bench, checkpoint, self_weight, then the rest
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "bench") out[it.key()] = it.value();
  return out;
}

}  // namespace curio_bench
