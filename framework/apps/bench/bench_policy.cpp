// SPDX-License-Identifier: MIT
// curio-bench: the policy's workloads A, B, D, R and P (apps/bench/bench_tool.hpp).
#include "bench_tool.hpp"

namespace curio_bench {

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

namespace {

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

}  // namespace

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

}  // namespace curio_bench
