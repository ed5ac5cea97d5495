// SPDX-License-Identifier: MIT
// The guarded plug-in calls of an episode's agent (curio/engine/rollout/agent.hpp).
#include <curio/engine/rollout/agent.hpp>

namespace curio {

void check_policy_choice(const QuestionChoice& c, int objects, int concepts, bool one_hop_allowed,
                         const std::string& policy) {
  const bool ok = c.target >= 0 && c.target < objects && c.concept_index >= 0 &&
                  c.concept_index < concepts && c.reference >= -1 && c.reference < objects &&
                  c.reference != c.target;
  if (!ok)
    throw PluginError(policy, "choose() returned an illegal choice (target " +
                                  std::to_string(c.target) + ", concept " +
                                  std::to_string(c.concept_index) + ", reference " +
                                  std::to_string(c.reference) + ") for " + std::to_string(objects) +
                                  " objects and " + std::to_string(concepts) + " concepts");
  if (c.reference >= 0 && !one_hop_allowed)
    throw PluginError(policy, "choose() picked a reference but its traits say asks_one_hop=false");
}

void predict_checked(VisualSystem& vision, const std::string& vision_name, const ImageRef& image,
                     int num_concepts, VisualGraph& out) {
  const int k_objects = static_cast<int>(image.boxes.size());
  call_plugin(vision_name, "predict", [&] { vision.predict(image, out); });
  if (out.num_objects() != k_objects || out.num_concepts() != num_concepts)
    throw PluginError(vision_name, "predict() returned " + std::to_string(out.num_objects()) +
                                       " objects x " + std::to_string(out.num_concepts()) +
                                       " concepts for an image with " + std::to_string(k_objects) +
                                       " x " + std::to_string(num_concepts));
}

}  // namespace curio
