// SPDX-License-Identifier: MIT
// Pre-trained visual systems for "Ours-Partial" (curio/engine/run/pretrain.hpp).
#include <curio/engine/run/pretrain.hpp>

#include <curio/engine/host/plugin_loader.hpp>
#include <curio/errors.hpp>

namespace curio {

TrainingRequest true_label_request(const Dataset& source, const AttributeSchema& target,
                                   const std::string& where) {
  const AttributeSchema& from = *source.schema;
  // state_map[a][s]: target state index of source state s of the source concept that
  // target concept a names; empty when the source has no such concept.
  std::vector<int> source_concept(static_cast<size_t>(target.num_concepts()), -1);
  std::vector<std::vector<int>> state_map(static_cast<size_t>(target.num_concepts()));
  for (int a = 0; a < target.num_concepts(); ++a) {
    const Concept& tc = target.concepts[static_cast<size_t>(a)];
    const int sa = from.index_of(tc.name);
    if (sa < 0) continue;
    source_concept[static_cast<size_t>(a)] = sa;
    for (const std::string& state : from.concepts[static_cast<size_t>(sa)].states) {
      const int t = tc.index_of(state);
      if (t < 0)
        throw ConfigError(where + ": " + tc.name + " '" + state + "' of dataset '" + source.name +
                          "' (schema " + from.name + ") is not a state of schema " + target.name +
                          ", so its objects cannot be labelled in it");
      state_map[static_cast<size_t>(a)].push_back(t);
    }
  }
  TrainingRequest request;
  request.concept_active.assign(static_cast<size_t>(target.num_concepts()), false);
  for (int i = 0; i < source.size(); ++i) {
    const Scene& scene = source.scenes[static_cast<size_t>(i)];
    for (int k = 0; k < scene.num_objects(); ++k) {
      TrainingExample ex;
      ex.image = &source.view.images[static_cast<size_t>(i)];
      ex.object = k;
      ex.labels.assign(static_cast<size_t>(target.num_concepts()), -1);
      for (int a = 0; a < target.num_concepts(); ++a) {
        const int sa = source_concept[static_cast<size_t>(a)];
        if (sa < 0) continue;
        const int s = scene.objects[static_cast<size_t>(k)].states[static_cast<size_t>(sa)];
        ex.labels[static_cast<size_t>(a)] =
            state_map[static_cast<size_t>(a)][static_cast<size_t>(s)];
        request.concept_active[static_cast<size_t>(a)] = true;
      }
      request.examples.push_back(std::move(ex));
    }
  }
  return request;
}

std::string pretrain_vision(const BoundPlugin& vision, const Dataset& source,
                            const AttributeSchema& target, const VisionPretraining& spec,
                            uint64_t seed) {
  TrainingRequest request = true_label_request(source, target, "pretrain");
  request.steps = spec.steps;
  request.learning_rate = spec.learning_rate;
  auto vis = vision.make_vision(seed, target);
  call_plugin(vision.name(), "prepare", [&] { vis->prepare(source.view); });
  call_plugin(vision.name(), "reset", [&] { vis->reset(seed); });
  call_plugin(vision.name(), "train", [&] { vis->train(request); });
  std::string state = call_plugin(vision.name(), "save_state", [&] { return vis->save_state(); });
  if (state.empty())
    throw ConfigError("vision_pretraining: vision plug-in '" + vision.name() +
                      "' saves no state (save_state() is empty), so it cannot start pre-trained");
  return state;
}

}  // namespace curio
