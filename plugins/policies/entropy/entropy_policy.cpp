// SPDX-License-Identifier: MIT
// The Entropy baseline (paper section 5.2): uncertain entries are likelier targets, certain
// objects likelier references.
//
//   P(target k, concept a)  ∝  H(p_k^a)                      (known entries: never)
//   use a reference with probability `reference_rate` (default 1/2)
//   P(reference j | k)      ∝  1 - U_j + eps,   j != k
//
// with U_j = mean_a H(p_j^a) / log n_a the object's normalised uncertainty and eps = 1e-3
// (so that a wholly unknown object keeps a small chance). When every entry is known the
// target falls back to uniform (the engine normally ends the dialog first). With
// `question_vision`, an entry the visual system set one-hot keeps the entropy of the visual
// belief it came from (curio/policy_util.hpp), so that wrong beliefs can be corrected.
// With `skip_refused`, a drawn question that the Oracle already refused on this image
// (curio::RefusedQuestions: it would be refused again) is drawn again, up to 16 times.
#include <cmath>

#include <curio/param_table.hpp>
#include <curio/plugin.hpp>
#include <curio/policy_util.hpp>

namespace {

class EntropyPolicy final : public curio::Policy {
 public:
  EntropyPolicy() {
    params_.number("reference_rate", &reference_rate_, "probability of asking a one-hop question",
                   0, 1);
    switches_.declare(params_);
  }
  std::vector<curio::ParamSpec> param_specs() const override { return params_.specs(); }
  void configure(const curio::PluginConfig& config) override { params_.configure(config); }
  curio::QuestionChoice choose(const curio::RoundState& s, curio::Rng& rng) override {
    const curio::GraphMemory& m = *s.memory;
    const int objects = m.num_objects(), concepts = m.num_concepts();
    weights_.assign(static_cast<size_t>(objects) * concepts, 0.0);
    for (int k = 0; k < objects; ++k)
      for (int a = 0; a < concepts; ++a)
        weights_[k * concepts + a] =
            switches_.question_vision ? curio::target_uncertainty(s, k, a, true) *
                                            std::log(static_cast<double>(m.beliefs().num_states(a)))
                                      : m.entropy(k, a);
    const auto draw = [&] {
      const int slot = rng.categorical(weights_);
      curio::QuestionChoice c{slot / concepts, slot % concepts, -1};
      if (objects > 1 && rng.uniform() < reference_rate_) {
        ref_weights_.assign(objects, 0.0);
        for (int j = 0; j < objects; ++j)
          if (j != c.target) ref_weights_[j] = 1.0 - curio::object_uncertainty(m, j) + 1e-3;
        c.reference = rng.categorical(ref_weights_);
      }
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
  double reference_rate_ = 0.5;
  curio::EntropySwitches switches_;
  curio::ParamTable params_;  // after the members it sets
  curio::RefusedQuestions refused_;
  std::vector<double> weights_, ref_weights_;
};

}  // namespace

CURIO_REGISTER_POLICY(EntropyPolicy, "entropy", "1.0.0",
                      "targets in proportion to entropy, low-entropy references (paper baseline)")
