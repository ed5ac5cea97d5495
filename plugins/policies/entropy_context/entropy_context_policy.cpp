// SPDX-License-Identifier: MIT
// The Entropy+Context baseline (paper section 5.2): uncertain targets that have a reliable
// (low-entropy) object nearby, which is then used as the reference, so that questions are
// grounded on objects with little ambiguity.
//
//   reliability  r_j    = 1 - U_j                (U_j: mean normalised entropy of object j)
//   context      c_k    = max_{j != k} r_j * exp(-d_kj / d_max)   (d: box-centre distance)
//   P(target k, concept a)  ∝  (H(p_k^a) / log n_a) * (eps + c_k),  eps = `context_floor`
//   reference    j*     = argmax_{j != k} r_j * exp(-d_kj / d_max)  if c_k >= `min_context`
//                         and c_k > 0, else none (a zero-hop question: a neighbour with
//                         nothing known is no ground, even at min_context 0)
//
// The default min_context is chosen on the Standard *val* split by
// experiments/sweeps/ec_min_context_val.yaml (its numbers, with their command, are in
// docs/history.md). A low bar grounds questions on objects with one known attribute ("the
// sphere"), whose descriptions are rarely unique, so most of those one-hop questions come
// back ambiguous or invalid: only a mostly-known neighbour is a reliable reference.
//
// Ties in j* go to the lowest index. Early in a dialog (nothing known) every c_k is 0 and it
// behaves like Entropy with zero-hop questions; as neighbours become known it grounds on
// them. It cannot tell whether the reference's own description is unambiguous, which is
// where it falls off (the paper's observation). With `question_vision`, an entry the visual
// system set one-hot keeps the normalised entropy of the visual belief it came from
// (curio/policy_util.hpp), so that wrong beliefs can be corrected.
// With `skip_refused`, a drawn question that the Oracle already refused on this image
// (curio::RefusedQuestions: it would be refused again) is drawn again, up to 16 times.
#include <curio/param_table.hpp>
#include <curio/plugin.hpp>
#include <curio/policy_util.hpp>

namespace {

class EntropyContextPolicy final : public curio::Policy {
 public:
  EntropyContextPolicy() {
    params_.number("context_floor", &floor_,
                   "target weight kept by objects without reliable neighbours", 0);
    params_.number("min_context", &min_context_,
                   "smallest reliability x affinity that makes a neighbour a reference", 0, 1);
    switches_.declare(params_);
  }
  std::vector<curio::ParamSpec> param_specs() const override { return params_.specs(); }
  void configure(const curio::PluginConfig& config) override { params_.configure(config); }
  curio::QuestionChoice choose(const curio::RoundState& s, curio::Rng& rng) override {
    const curio::GraphMemory& m = *s.memory;
    const std::vector<curio::Box>& boxes = *s.boxes;
    const int objects = m.num_objects(), concepts = m.num_concepts();
    const double d_max = curio::max_center_distance(boxes);
    reliability_.resize(objects);
    for (int j = 0; j < objects; ++j) reliability_[j] = 1.0 - curio::object_uncertainty(m, j);
    best_ref_.assign(objects, -1);
    context_.assign(objects, 0.0);
    for (int k = 0; k < objects; ++k)
      for (int j = 0; j < objects; ++j) {
        if (j == k) continue;
        const double v = reliability_[j] * curio::spatial_affinity(boxes, k, j, d_max);
        if (v > context_[k]) context_[k] = v, best_ref_[k] = j;
      }
    weights_.assign(static_cast<size_t>(objects) * concepts, 0.0);
    for (int k = 0; k < objects; ++k)
      for (int a = 0; a < concepts; ++a)
        weights_[k * concepts + a] =
            curio::target_uncertainty(s, k, a, switches_.question_vision) * (floor_ + context_[k]);
    const auto draw = [&] {
      const int slot = rng.categorical(weights_);
      curio::QuestionChoice c{slot / concepts, slot % concepts, -1};
      if (best_ref_[c.target] >= 0 && context_[c.target] >= min_context_)
        c.reference = best_ref_[c.target];
      return c;
    };
    curio::QuestionChoice c = draw();
    for (int n = 0; switches_.skip_refused && n < kRedraws && refused_.refused(s, c); ++n)
      c = draw();
    return c;
  }
  void begin_image(int, int) override { refused_.clear(); }
  void observe(const curio::RoundOutcome& outcome) override { refused_.observe(outcome); }

 private:
  static constexpr int kRedraws = 16;
  double floor_ = 0.05, min_context_ = 0.7;
  curio::EntropySwitches switches_;
  curio::ParamTable params_;  // after the members it sets
  curio::RefusedQuestions refused_;
  std::vector<double> reliability_, context_, weights_;
  std::vector<int> best_ref_;
};

}  // namespace

CURIO_REGISTER_POLICY(EntropyContextPolicy, "entropy_context", "1.0.0",
                      "uncertain targets grounded on reliable nearby references (paper baseline)")
