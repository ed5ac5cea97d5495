// SPDX-License-Identifier: MIT
// The learned question policy (paper sections 3.2-3.3, Algorithm 2): a PolicyNetwork (curio's
// or the paper's, learned_net.hpp) driven through the Policy interface, trained by advantage
// actor-critic across episodes.
//
// Acting: per round one LSTM step and the target branch give pi over the K x |A| slots; the
// reference branch, run for the chosen target, gives rho over the other objects and the
// use-reference probability. In training the behaviour policy is the epsilon mixture
// mu = (1 - epsilon) pi + epsilon uniform (the paper's epsilon = 0.1 exploration); its
// log-probability is what the update differentiates, so the update is on-policy. At test
// (EpisodeInfo::training false) every choice is the argmax (use a reference when p >= 1/2).
//
// Learning: after each image's dialog, the loss of its rounds is back-propagated through
// time and the gradients are summed; end_episode() scales them by 1 / (rounds played),
// clips their global norm and takes one Adam step. The parameters are fixed within an
// episode, so this equals one update on the whole episode's loss, in bounded memory.
#pragma once

#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <curio/nn/adam.hpp>
#include <curio/nn/sampling.hpp>
#include <curio/nn/serialize.hpp>
#include <curio/policy.hpp>
#include <curio/policy_util.hpp>

#include <curio/io/bounded_read.hpp>
#include "learned_net.hpp"

namespace curio::learned {

/// Checkpoint blob kind and payload version (inside the curio::nn blob envelope).
inline constexpr char kCheckpointKind[] = "learned_policy";
/// 2 added source_input (1 reads as off); 3 added the architecture and its concept count
/// (1 and 2 read as curio's network).
inline constexpr uint32_t kCheckpointVersion = 3;

/// The `learned` policy plug-in.
class LearnedPolicy final : public Policy {
 public:
  std::vector<ParamSpec> param_specs() const override {
    return {
        {"checkpoint", ParamType::path, "", false,
         "policy checkpoint to start from (curio-train's policy_training.checkpoint); empty needs "
         "random_init: true"},
        {"random_init", ParamType::boolean, "false", false,
         "start from random weights when no checkpoint is given (what curio-train does); "
         "without it a missing checkpoint is an error, never a silent untrained policy"},
        {"learning_rate", ParamType::number, "0.003", false, "Adam step size per episode"},
        {"gamma", ParamType::number, "0.5", false,
         "discount of rewards within a dialog (0.99 learns far slower: see docs)"},
        {"entropy_weight", ParamType::number, "0.01", false, "weight of the entropy bonus"},
        {"value_weight", ParamType::number, "0.5", false, "weight of the value loss"},
        {"epsilon", ParamType::number, "0.1", false, "uniform exploration share in training"},
        {"architecture", ParamType::string, "curio", false,
         "curio (per-slot LSTM, self-weighted normalised convolutions) | paper (the paper "
         "appendix's network exactly; docs/learned_policy.md)"},
        {"self_weight", ParamType::boolean, "false", false,
         "architecture: paper only: add W_s z_i to every graph convolution (against "
         "over-smoothing; false is the paper exactly)"},
        {"concepts", ParamType::integer, "4", false,
         "concepts per object the paper network is built for (architecture: paper only)"},
        {"hidden", ParamType::integer, "64", false,
         "LSTM units per object at 4 concepts (hidden / 4 per concept slot)"},
        {"mask", ParamType::string, "all", false,
         "one-hot entries that cannot be targets: all | answered (beliefs from the visual "
         "system stay choosable) | none (the network must learn to avoid them)"},
        {"source_input", ParamType::boolean, "false", false,
         "add a channel: the entry is one-hot from the visual system, not from an answer"},
        {"spatial_inputs", ParamType::boolean, "true", false,
         "add the boxes' P and L facts to the paper's 8 input channels (false: paper only)"},
        {"reward", ParamType::string, "entries", false,
         "reward unit: entries (S_t - S_{t-1} times K x |A|) | recall (S_t - S_{t-1})"},
        {"grad_clip", ParamType::number, "5", false,
         "clip the episode gradient's global norm to this (0: no clipping)"},
        {"output_init", ParamType::string, "random", false,
         "the heads' last layers at the start of training: random (drawn like every layer) | "
         "zero_value (the value heads' at zero: V = 0) | zero (every head's at zero: V = 0, "
         "a uniform policy, one-hop with p = 1/2; docs/learned_policy.md, seeds that stall)"},
        {"skip_refused", ParamType::boolean, "false", false,
         "greedy play (evaluation) passes over questions the Oracle refused before on this "
         "image, in the network's order of preference (training samples and is unchanged)"},
        {"verify_below", ParamType::number, "0", false,
         "greedy play (evaluation): before the question about the last unknown entry (which "
         "ends an all_known dialog), and after it under all_confirmed, ask about the visual "
         "system's unconfirmed one-hot beliefs whose confidence is below this, least "
         "confident first, while rounds are left (0: never; training is unchanged; "
         "docs/learned_policy.md)"},
    };
  }

  void configure(const PluginConfig& config) override {
    NetConfig net;
    const std::string architecture = config.get_string("architecture");
    if (architecture == "curio") {
      net.architecture = Architecture::kCurio;
    } else if (architecture == "paper") {
      net.architecture = Architecture::kPaper;
    } else {
      throw config.error("architecture", "expected curio or paper, got '" + architecture + "'");
    }
    const int64_t concepts = config.get_int("concepts");
    if (concepts < 1 || concepts > 64) throw config.error("concepts", "must lie in 1..64");
    net.concepts = static_cast<int>(concepts);
    net.self_weight = config.get_bool("self_weight");
    // Checked in 64 bits before it becomes an int: 2^32 + 64 must not run as 64.
    const int64_t hidden = config.get_int("hidden");
    if (hidden < 4 || hidden > 4096 || hidden % 4 != 0)
      throw config.error("hidden", "must be a multiple of 4 in 4..4096");
    net.hidden = static_cast<int>(hidden);
    const std::string mask = config.get_string("mask");
    if (mask == "all") {
      net.mask = Mask::kAll;
    } else if (mask == "answered") {
      net.mask = Mask::kAnswered;
    } else if (mask == "none") {
      net.mask = Mask::kNone;
    } else {
      throw config.error("mask", "expected all, answered or none, got '" + mask + "'");
    }
    net.source_input = config.get_bool("source_input");
    net.spatial_inputs = config.get_bool("spatial_inputs");
    loss_.gamma = config.get_double("gamma");
    loss_.entropy_weight = config.get_double("entropy_weight");
    loss_.value_weight = config.get_double("value_weight");
    loss_.epsilon = config.get_double("epsilon");
    learning_rate_ = config.get_double("learning_rate");
    grad_clip_ = config.get_double("grad_clip");
    skip_refused_ = config.get_bool("skip_refused");
    verify_below_ = config.get_double("verify_below");
    if (!(verify_below_ >= 0 && verify_below_ <= 1))
      throw config.error("verify_below", "must lie in [0, 1]");
    const std::string reward = config.get_string("reward");
    if (reward != "entries" && reward != "recall")
      throw config.error("reward", "expected entries or recall, got '" + reward + "'");
    reward_per_entry_ = reward == "entries";
    if (!(loss_.gamma >= 0 && loss_.gamma <= 1)) throw config.error("gamma", "must lie in [0, 1]");
    if (!(loss_.epsilon >= 0 && loss_.epsilon < 1))
      throw config.error("epsilon", "must lie in [0, 1)");
    if (!(learning_rate_ > 0 && learning_rate_ <= 1))
      throw config.error("learning_rate", "must lie in (0, 1]");
    if (!(loss_.entropy_weight >= 0)) throw config.error("entropy_weight", "must be >= 0");
    if (!(loss_.value_weight >= 0)) throw config.error("value_weight", "must be >= 0");
    if (!(grad_clip_ >= 0)) throw config.error("grad_clip", "must be >= 0");
    net_ = make_network(net);
    Rng init(config.seed ^ 0x6c6561726e6564ull);  // "learned"
    net_->init(init);
    const std::string output_init = config.get_string("output_init");
    if (output_init == "zero_value" || output_init == "zero") net_->zero_value_outputs();
    if (output_init == "zero") net_->zero_policy_outputs();
    if (output_init != "random" && output_init != "zero_value" && output_init != "zero")
      throw config.error("output_init",
                         "expected random, zero_value or zero, got '" + output_init + "'");
    adam_ = nn::Adam();
    updates_ = 0;
    const std::string& path = config.get_string("checkpoint");
    if (path.empty() && !config.get_bool("random_init"))
      throw config.error(
          "checkpoint",
          "no checkpoint given: name one (e.g. experiments/checkpoints/learned.ckpt) "
          "or set random_init: true for an untrained policy (to train it)");
    if (!path.empty()) {
      try {
        // A FIFO or /dev/zero named as the checkpoint would be read for ever.
        load_state(read_regular_file(path, kMaxCheckpointBytes, "checkpoint", "a checkpoint"));
      } catch (const Error& e) {
        throw config.error("checkpoint", e.what());
      }
    }
  }

  void begin_episode(const EpisodeInfo& episode) override {
    training_ = episode.training;
    defer_ = episode.training && episode.defer_update;
    image_open_ = false;
    net_->parameters().zero_grad();
    episode_ = EpisodeSums{};
    update_.clear();
  }

  void begin_image(int num_objects, int num_concepts) override {
    finish_image();
    refused_.clear();
    verified_.clear();
    objects_ = num_objects;
    concepts_ = num_concepts;
    image_open_ = false;  // the network starts at the first choose(), which has the boxes
  }

  QuestionChoice choose(const RoundState& s, Rng& rng) override {
    const GraphMemory& m = *s.memory;
    if (!image_open_) open_image(s);
    for (int k = 0; k < objects_; ++k)
      for (int a = 0; a < concepts_; ++a) {
        entropy_(k, a) = normalized_entropy(m, k, a);
        from_vision_(k, a) = m.source(k, a) == BeliefSource::bottom_up ? 1.0 : 0.0;
      }
    RoundInput in{&entropy_, last_slot_, last_reference_, last_valid_, &from_vision_};
    RoundOutputs& r = net_->forward_target(in);
    const double eps = training_ ? loss_.epsilon : 0.0;
    RoundAction act;
    if (!training_ && verify_below_ > 0 && vision_to_verify(s, r, act)) {
      r.action = act;
      return {act.slot / concepts_, act.slot % concepts_, act.reference};
    }
    if (!training_ && skip_refused_ && refused_.size() > 0 && unrefused_greedy(s, r, act)) {
      r.action = act;
      return {act.slot / concepts_, act.slot % concepts_, act.reference};
    }
    if (!training_) {
      act.slot = nn::argmax(r.pi);
    } else if (eps > 0 && rng.uniform() < eps) {
      int pick = rng.below(r.num_choosable);
      for (int q = 0; q < static_cast<int>(r.choosable.size()); ++q)
        if (r.choosable[q] && pick-- == 0) {
          act.slot = q;
          break;
        }
    } else {
      act.slot = nn::sample_categorical(r.pi, rng);
    }
    const int target = act.slot / concepts_;
    if (objects_ > 1) {
      net_->forward_reference(act.slot);
      if (!training_) {
        act.use_reference = r.p_use >= 0.5;
      } else if (eps > 0 && rng.uniform() < eps) {
        act.use_reference = rng.uniform() < 0.5;
      } else {
        act.use_reference = nn::sample_bernoulli(r.p_use, rng);
      }
      if (act.use_reference) {
        int ci;
        if (!training_) {
          ci = nn::argmax(r.rho);
        } else if (eps > 0 && rng.uniform() < eps) {
          ci = rng.below(objects_ - 1);
        } else {
          ci = nn::sample_categorical(r.rho, rng);
        }
        act.reference = PolicyNetwork::candidate_object(ci, target);
      }
    }
    r.action = act;
    return {target, act.slot % concepts_, act.reference};
  }

  void observe(const RoundOutcome& outcome) override {
    RoundOutputs& r = net_->round(net_->rounds() - 1);
    r.reward = outcome.reward * (reward_per_entry_ ? objects_ * concepts_ : 1.0);
    last_slot_ = r.action.slot;
    last_reference_ = r.action.reference;
    last_valid_ = outcome.answer != nullptr && outcome.answer->valid();
    refused_.observe(outcome);
    if (outcome.dialog_over) finish_image();
  }

  void end_episode() override {
    finish_image();
    if (!training_ || episode_.rounds == 0) return;
    const nn::ParameterSet& p = net_->parameters();
    const double scale = 1.0 / episode_.rounds;
    for (nn::Parameter* q : p) q->grad *= scale;
    const double n = episode_.rounds;
    const double norm = gradient_norm();
    stats_ = {
        {"policy_entropy", episode_.target_entropy / n}, {"value_loss", episode_.loss.value / n},
        {"mean_advantage", episode_.loss.advantage / n}, {"mean_return", episode_.loss.ret / n},
        {"one_hop_share", episode_.one_hop / n},         {"grad_norm", norm}};
    if (defer_) {
      update_ = encode_gradient(p);
      p.zero_grad();
      return;
    }
    step(norm);
  }

  std::string take_update() override { return std::move(update_); }

  // The batch's gradient is the mean of its episodes' (each already the mean over its
  // rounds), summed in the order given and starting from the first, so that a batch of one
  // takes exactly the step end_episode() takes without deferring.
  void apply_updates(const std::vector<std::string>& updates) override {
    if (updates.empty()) return;
    const nn::ParameterSet& p = net_->parameters();
    for (const std::string& u : updates) check_update(p, u);  // all, before touching any
    for (size_t u = 0; u < updates.size(); ++u) add_gradient(p, updates[u], u == 0);
    if (updates.size() > 1) {
      const double scale = 1.0 / static_cast<double>(updates.size());
      for (nn::Parameter* q : p) q->grad *= scale;
    }
    step(gradient_norm());
  }

  std::vector<std::pair<std::string, double>> training_stats() const override { return stats_; }
  PolicyTraits traits() const override { return {true, true, true}; }

  std::string save_state() const override {
    nn::ByteWriter w(kCheckpointKind);
    w.u32(kCheckpointVersion);
    const NetConfig& c = net_->config();
    w.u32(static_cast<uint32_t>(c.hidden));
    w.u32(static_cast<uint32_t>(c.target_width));
    w.u32(static_cast<uint32_t>(c.reference_width));
    w.u8(c.spatial_inputs ? 1 : 0);
    w.u8(c.source_input ? 1 : 0);
    // 0 curio, 1 the paper's network, 2 the paper's with self weights.
    w.u8(c.architecture == Architecture::kPaper ? (c.self_weight ? 2 : 1) : 0);
    w.u32(static_cast<uint32_t>(c.concepts));
    w.i64(updates_);
    nn::write_parameters(w, net_->parameters());
    nn::write_adam(w, adam_);
    return w.finish();
  }

  void load_state(const std::string& bytes) override {
    nn::ByteReader r(bytes, kCheckpointKind, "learned policy checkpoint");
    const uint32_t version = r.u32();
    if (version < 1 || version > kCheckpointVersion)
      r.fail("payload version " + std::to_string(version) +
             " is not supported (this build reads 1 to " + std::to_string(kCheckpointVersion) +
             ")");
    const NetConfig& c = net_->config();
    const int hidden = static_cast<int>(r.u32());
    const int tw = static_cast<int>(r.u32());
    const int rw = static_cast<int>(r.u32());
    const bool spatial = r.u8() != 0;
    const bool source = version >= 2 && r.u8() != 0;
    const uint8_t arch_byte = version >= 3 ? r.u8() : 0;
    if (arch_byte > 2) r.fail("unknown architecture code " + std::to_string(arch_byte));
    const Architecture arch = arch_byte >= 1 ? Architecture::kPaper : Architecture::kCurio;
    const bool self_weight = arch_byte == 2;
    const uint32_t concepts = version >= 3 ? r.u32() : static_cast<uint32_t>(c.concepts);
    if (arch != c.architecture)
      r.fail(std::string("written by the ") + architecture_name(arch) +
             " network; set "
             "params.architecture to " +
             architecture_name(arch));
    if (arch == Architecture::kPaper && self_weight != c.self_weight)
      r.fail(std::string("written by a paper network ") + (self_weight ? "with" : "without") +
             " self weights; set params.self_weight to " + (self_weight ? "true" : "false"));
    if (arch == Architecture::kPaper && concepts != static_cast<uint32_t>(c.concepts))
      r.fail("written by a paper network for " + std::to_string(concepts) +
             " concepts; set params.concepts to " + std::to_string(concepts));
    if (hidden != c.hidden || tw != c.target_width || rw != c.reference_width)
      r.fail("written by a network with hidden " + std::to_string(hidden) + " (widths " +
             std::to_string(tw) + ", " + std::to_string(rw) + "), this one has hidden " +
             std::to_string(c.hidden) + "; set params.hidden to match");
    if (spatial != c.spatial_inputs)
      r.fail(std::string("written by a network ") + (spatial ? "with" : "without") +
             " spatial inputs; set params.spatial_inputs to " + (spatial ? "true" : "false"));
    if (source != c.source_input)
      r.fail(std::string("written by a network ") + (source ? "with" : "without") +
             " the source channel; set params.source_input to " + (source ? "true" : "false"));
    const int64_t updates = r.i64();
    // Read into copies first, so that a bad blob changes nothing.
    const std::unique_ptr<PolicyNetwork> scratch = make_network(c);
    nn::read_parameters(r, scratch->parameters());
    nn::Adam adam;
    nn::read_adam(r, adam);
    r.expect_end();
    const nn::ParameterSet& mine = net_->parameters();
    for (int i = 0; i < mine.size(); ++i) mine[i].value = scratch->parameters()[i].value;
    adam_ = std::move(adam);
    updates_ = updates;
  }

  /// For tests and tools: the network and the number of updates taken.
  PolicyNetwork& net() { return *net_; }
  int64_t updates() const { return updates_; }

 private:
  struct EpisodeSums {
    ImageLoss loss;
    double target_entropy = 0.0, one_hop = 0.0;
    int rounds = 0;
  };

  double gradient_norm() const {
    double norm2 = 0.0;
    for (const nn::Parameter* q : net_->parameters()) norm2 += q->grad.squaredNorm();
    return std::sqrt(norm2);
  }

  // One optimiser step on the gradients held, whose global norm is `norm`: clipping, then Adam.
  void step(double norm) {
    const nn::ParameterSet& p = net_->parameters();
    grad_norm_ = norm;
    if (grad_clip_ > 0 && grad_norm_ > grad_clip_)
      for (nn::Parameter* q : p) q->grad *= grad_clip_ / grad_norm_;
    adam_.step(p, learning_rate_);
    p.zero_grad();
    ++updates_;
  }

  // An update is the parameters' gradients, in parameter order, as raw doubles after a
  // magic and a count: bytes only the same network can take.
  static constexpr char kUpdateMagic[8] = {'C', 'U', 'R', 'I', 'O', 'G', 'R', 'D'};
  static std::string encode_gradient(const nn::ParameterSet& p) {
    uint64_t count = 0;
    for (const nn::Parameter* q : p) count += static_cast<uint64_t>(q->grad.size());
    std::string out(kUpdateMagic, 8);
    out.append(reinterpret_cast<const char*>(&count), 8);
    for (const nn::Parameter* q : p)
      out.append(reinterpret_cast<const char*>(q->grad.data()),
                 static_cast<size_t>(q->grad.size()) * sizeof(double));
    return out;
  }
  static void check_update(const nn::ParameterSet& p, const std::string& bytes) {
    uint64_t count = 0, expected = 0;
    for (const nn::Parameter* q : p) expected += static_cast<uint64_t>(q->grad.size());
    if (bytes.size() < 16 || std::memcmp(bytes.data(), kUpdateMagic, 8) != 0)
      throw Error("learned policy: an update that is not a learned-policy gradient");
    std::memcpy(&count, bytes.data() + 8, 8);
    if (count != expected || bytes.size() != 16 + count * sizeof(double))
      throw Error("learned policy: an update of " + std::to_string(count) +
                  " values for a network of " + std::to_string(expected));
  }
  static void add_gradient(const nn::ParameterSet& p, const std::string& bytes, bool first) {
    const char* at = bytes.data() + 16;
    for (nn::Parameter* q : p) {
      const size_t n = static_cast<size_t>(q->grad.size());
      const Eigen::Map<const Matrix> g(reinterpret_cast<const double*>(at), q->grad.rows(),
                                       q->grad.cols());
      if (first)
        q->grad = g;
      else
        q->grad += g;
      at += n * sizeof(double);
    }
  }

  void open_image(const RoundState& s) {
    const auto& boxes = *s.boxes;
    if (static_cast<int>(boxes.size()) != objects_ || s.memory->num_concepts() != concepts_) {
      objects_ = static_cast<int>(boxes.size());
      concepts_ = s.memory->num_concepts();
    }
    const double w = s.image_width > 0 ? s.image_width : 1.0;
    const double h = s.image_height > 0 ? s.image_height : 1.0;
    box_rows_.resize(objects_, 4);
    centres_.resize(objects_, 2);
    for (int k = 0; k < objects_; ++k) {
      const Box& b = boxes[k];
      box_rows_(k, 0) = b.x1 / w;
      box_rows_(k, 1) = b.y1 / h;
      box_rows_(k, 2) = b.x2 / w;
      box_rows_(k, 3) = b.y2 / h;
      centres_(k, 0) = b.center_x();
      centres_(k, 1) = b.center_y();
    }
    entropy_.resize(objects_, concepts_);
    from_vision_.resize(objects_, concepts_);
    if (net_->config().spatial_inputs) spatial_facts(boxes, w, h, facts_);
    net_->begin_image(box_rows_, centres_, concepts_, training_, s.budget, &facts_);
    last_slot_ = -1;
    last_reference_ = -1;
    last_valid_ = false;
    image_open_ = true;
  }

  // The greedy action among the questions not refused on this image: slots by decreasing
  // pi, each worded first as the network prefers (a reference or none; references by
  // decreasing rho), then the other ways. A greedy policy otherwise repeats a refused
  // question, since a refusal hardly changes its inputs. False when every way is refused
  // (the caller then plays plain greedy).
  bool unrefused_greedy(const RoundState& s, RoundOutputs& r, RoundAction& act) {
    slot_order_.clear();
    for (int q = 0; q < static_cast<int>(r.choosable.size()); ++q)
      if (r.choosable[q]) slot_order_.push_back(q);
    std::stable_sort(slot_order_.begin(), slot_order_.end(),
                     [&](int x, int y) { return r.pi(x) > r.pi(y); });
    for (const int q : slot_order_)
      if (unrefused_wording(s, r, q, act)) return true;
    return false;
  }

  // Slot q worded first as the network prefers (a reference or none; references by
  // decreasing rho), then the other ways, skipping what the Oracle refused on this image.
  // False when every way is refused.
  bool unrefused_wording(const RoundState& s, RoundOutputs& r, int q, RoundAction& act) {
    const int target = q / concepts_, a = q % concepts_;
    const auto take = [&](int reference) {
      if (refused_.refused(s, QuestionChoice{target, a, reference})) return false;
      act = {q, reference >= 0, reference};
      return true;
    };
    const bool prefer_reference = objects_ > 1 && net_->forward_reference(q).p_use >= 0.5;
    if (!prefer_reference && take(-1)) return true;
    ref_order_.clear();
    for (int i = 0; objects_ > 1 && i < objects_ - 1; ++i) ref_order_.push_back(i);
    std::stable_sort(ref_order_.begin(), ref_order_.end(),
                     [&](int x, int y) { return r.rho(x) > r.rho(y); });
    for (const int i : ref_order_)
      if (take(PolicyNetwork::candidate_object(i, target))) return true;
    return prefer_reference && take(-1);
  }

  // verify_below: f_v's one-hot beliefs are "known" and never asked, yet some are wrong,
  // and an all_known dialog ends at the last unknown entry with rounds to spare. While one
  // unknown entry (or none) is left and a round can be spared for it, the least confident
  // unconfirmed belief of f_v under verify_below is asked instead, in a wording not refused
  // on this image.
  bool vision_to_verify(const RoundState& s, RoundOutputs& r, RoundAction& act) {
    if (s.visual == nullptr || s.visual->num_objects() != objects_ ||
        s.visual->num_concepts() != concepts_)
      return false;
    int unknown = 0;
    for (int k = 0; k < objects_; ++k)
      for (int a = 0; a < concepts_; ++a) unknown += entropy_(k, a) > 0.0 ? 1 : 0;
    const int rounds_left = s.budget - s.round + 1;  // this one included
    if (unknown > 1 || rounds_left <= unknown) return false;
    const GraphMemory& m = *s.memory;
    for (;;) {
      int best = -1;
      double best_confidence = 2.0;
      for (int k = 0; k < objects_; ++k)
        for (int a = 0; a < concepts_; ++a) {
          const int q = k * concepts_ + a;
          if (m.source(k, a) != BeliefSource::bottom_up || verified_.count(q)) continue;
          const double confidence = s.visual->concept_matrix(a).row(k).maxCoeff();
          if (confidence < verify_below_ && confidence < best_confidence)
            best = q, best_confidence = confidence;
        }
      if (best < 0) return false;
      verified_.insert(best);  // asked once: an answer about another object does not repeat it
      if (unrefused_wording(s, r, best, act)) return true;
    }
  }

  // Back-propagates the open image's dialog (training) and closes it.
  void finish_image() {
    if (!image_open_) return;
    image_open_ = false;
    if (!training_ || net_->rounds() == 0) return;
    const ImageLoss l = net_->finish_image(loss_, true);
    episode_.loss.total += l.total;
    episode_.loss.value += l.value;
    episode_.loss.advantage += l.advantage;
    episode_.loss.ret += l.ret;
    episode_.rounds += l.rounds;
    for (int t = 0; t < net_->rounds(); ++t) {
      const RoundOutputs& r = net_->round(t);
      for (int q = 0; q < r.pi.size(); ++q)
        if (r.pi(q) > 0) episode_.target_entropy -= r.pi(q) * std::log(r.pi(q));
      episode_.one_hop += r.action.use_reference ? 1.0 : 0.0;
    }
  }

  std::unique_ptr<PolicyNetwork> net_;
  nn::Adam adam_;
  LossOptions loss_;
  double learning_rate_ = 1e-3, grad_clip_ = 5.0, grad_norm_ = 0.0;
  bool reward_per_entry_ = true, skip_refused_ = false;
  double verify_below_ = 0.0;
  int64_t updates_ = 0;
  RefusedQuestions refused_;
  std::vector<int> slot_order_, ref_order_;
  std::set<int> verified_;  ///< slots verify_below asked about on this image

  bool training_ = false, defer_ = false, image_open_ = false;
  std::string update_;  ///< the deferred episode's gradient, until take_update()
  int objects_ = 0, concepts_ = 0;
  int last_slot_ = -1, last_reference_ = -1;
  bool last_valid_ = false;
  Matrix box_rows_, centres_, entropy_, from_vision_;
  SpatialFacts facts_;
  EpisodeSums episode_;
  std::vector<std::pair<std::string, double>> stats_;
};

}  // namespace curio::learned
