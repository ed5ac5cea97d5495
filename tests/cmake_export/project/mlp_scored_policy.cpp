// SPDX-License-Identifier: MIT
// An out-of-tree policy that uses the installed nn library (curio::nn): a small MLP scores
// every unknown (object, concept) entry from its entropy and box, and the best is asked.
// It proves that <curio/nn/...> links from an installed prefix, not how to ask well.
#include <curio/nn/mlp.hpp>
#include <curio/plugin.hpp>

namespace {

class MlpScored final : public curio::Policy {
 public:
  MlpScored() : mlp_("score", {3, 8, 1}) {
    curio::Rng rng(7);
    mlp_.init(rng);
  }
  curio::QuestionChoice choose(const curio::RoundState& state, curio::Rng&) override {
    const curio::GraphMemory& m = *state.memory;
    int rows = 0;
    for (int k = 0; k < m.num_objects(); ++k)
      for (int a = 0; a < m.num_concepts(); ++a) rows += m.is_one_hot(k, a) ? 0 : 1;
    if (rows == 0) return {0, 0, -1};
    curio::nn::Matrix x(rows, 3);
    std::vector<std::pair<int, int>> entry;
    for (int k = 0; k < m.num_objects(); ++k)
      for (int a = 0; a < m.num_concepts(); ++a) {
        if (m.is_one_hot(k, a)) continue;
        const auto& b = (*state.boxes)[static_cast<size_t>(k)];
        x.row(static_cast<int>(entry.size())) << m.entropy(k, a), b.x1 / 480.0, b.y1 / 320.0;
        entry.emplace_back(k, a);
      }
    mlp_.forward(x, cache_);
    int best = 0;
    for (int r = 1; r < rows; ++r)
      if (cache_.out(r, 0) > cache_.out(best, 0)) best = r;
    return {entry[static_cast<size_t>(best)].first, entry[static_cast<size_t>(best)].second, -1};
  }
  curio::PolicyTraits traits() const override { return {false, false}; }

 private:
  curio::nn::Mlp mlp_;
  curio::nn::MlpCache cache_;
};

}  // namespace

CURIO_REGISTER_POLICY(MlpScored, "mlp_scored", "0.1.0",
                      "asks the unknown entry a fixed random MLP scores highest (curio::nn test)")
