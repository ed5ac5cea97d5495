// SPDX-License-Identifier: MIT
// The question bound (curio/engine/rollout/question_bound.hpp).
#include <curio/engine/rollout/question_bound.hpp>

#include <curio/core/composer.hpp>

namespace curio {

QuestionBound question_bound(const AttributeSchema& schema, const GraphMemory& start,
                             const Scene& truth, const std::vector<Box>& boxes, int image_width,
                             int image_height, DialogEnd dialog_end, const OracleReply& oracle,
                             ComposerOptions wording) {
  const int objects = start.num_objects(), concepts = start.num_concepts();
  QuestionBound b;
  b.entries = objects * concepts;
  auto right = [&](const GraphMemory& m, int k, int a) {
    return m.known_state(k, a) >= 0 && m.known_state(k, a) == truth.objects[k].states[a];
  };
  for (int k = 0; k < objects; ++k)
    for (int a = 0; a < concepts; ++a) b.right_at_start += right(start, k, a);
  if (dialog_end == DialogEnd::all_known && start.all_one_hot()) return b;

  GraphMemory memory = start;
  BeliefComposer composer;
  composer.bind(schema, memory, boxes, image_width, image_height, wording);
  std::vector<std::pair<int, int>> layer;
  for (;;) {
    layer.clear();
    for (int k = 0; k < objects; ++k)
      for (int a = 0; a < concepts; ++a) {
        if (right(memory, k, a)) continue;
        const int truth_state = truth.objects[k].states[a];
        for (int j = -1; j < objects; ++j) {
          if (j == k) continue;
          const Answer reply = oracle(composer.compose({k, a, j}));
          if (reply.valid() && reply.concept_index == a && reply.state == truth_state) {
            layer.emplace_back(k, a);
            break;
          }
        }
      }
    if (layer.empty()) break;
    // The whole layer at once: each of its questions was answerable from this memory.
    for (const auto& [k, a] : layer) memory.apply_answer(k, a, truth.objects[k].states[a]);
    b.layers.push_back(static_cast<int>(layer.size()));
    b.reachable += static_cast<int>(layer.size());
  }
  return b;
}

}  // namespace curio
