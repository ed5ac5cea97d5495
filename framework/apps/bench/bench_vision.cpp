// SPDX-License-Identifier: MIT
// curio-bench: the visual system's workload C (apps/bench/bench_tool.hpp).
#include "bench_tool.hpp"

namespace curio_bench {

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

}  // namespace curio_bench
