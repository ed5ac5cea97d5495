// SPDX-License-Identifier: MIT
// The `learned` plug-in as the engine loads it (from the build tree's plugins/), behind a
// Policy that forwards every call, so that the tests drive the very class an experiment runs.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <curio/engine/host/plugin_loader.hpp>
#include <curio/learned/checkpoint.hpp>
#include <curio/policy.hpp>

namespace curio::learned {

class LearnedPolicy final : public Policy {
 public:
  LearnedPolicy() : p_(instantiate<Policy>(registry().find(PluginKind::policy, "learned"))) {}

  std::vector<ParamSpec> param_specs() const override { return p_->param_specs(); }
  void configure(const PluginConfig& c) override { p_->configure(c); }
  void begin_episode(const EpisodeInfo& e) override { p_->begin_episode(e); }
  void begin_image(int k, int c) override { p_->begin_image(k, c); }
  QuestionChoice choose(const RoundState& s, Rng& rng) override { return p_->choose(s, rng); }
  void observe(const RoundOutcome& o) override { p_->observe(o); }
  void end_episode() override { p_->end_episode(); }
  std::vector<std::pair<std::string, double>> training_stats() const override {
    return p_->training_stats();
  }
  PolicyTraits traits() const override { return p_->traits(); }
  std::string save_state() const override { return p_->save_state(); }
  void load_state(const std::string& bytes) override { p_->load_state(bytes); }
  std::string take_update() override { return p_->take_update(); }
  void apply_updates(const std::vector<std::string>& u) override { p_->apply_updates(u); }

  /// The Adam steps taken, as the policy's checkpoint records them.
  int64_t updates() const { return checkpoint_updates(p_->save_state()); }

 private:
  static const PluginRegistry& registry() {
    static const PluginRegistry r({CURIO_TEST_PLUGIN_DIR});
    return r;
  }
  PluginPtr<Policy> p_;
};

}  // namespace curio::learned
