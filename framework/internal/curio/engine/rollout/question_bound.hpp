// SPDX-License-Identifier: MIT
// curio/engine/rollout/question_bound.hpp: the highest graph recall any sequence of questions can
// reach on one image, with curio's composer and the experiment's Oracle, from the memory
// the dialog starts with (docs/semantics.md, The question bound).
#pragma once

#include <functional>
#include <vector>

#include <curio/beliefs.hpp>
#include <curio/box.hpp>
#include <curio/core/composer.hpp>
#include <curio/engine/config/rollout_options.hpp>
#include <curio/question.hpp>
#include <curio/scene.hpp>
#include <curio/schema.hpp>

namespace curio {

/// What one image allows. An entry is *reachable* when some question about it, composed
/// from a memory the dialog can get to by right answers, makes the Oracle answer its true
/// state. Reachable entries form layers: layer 1 is answerable from the start memory,
/// layer n + 1 once layers 1..n are in the memory (an answer makes the target easier to
/// describe, as a target or as a reference).
struct QuestionBound {
  int entries = 0;          ///< K x |A|
  int right_at_start = 0;   ///< entries one-hot on their true state before any question
  int reachable = 0;        ///< entries not right at the start that questions can make right
  std::vector<int> layers;  ///< reachable entries per layer, in order

  /// The bound after `questions` questions: each answer makes at most one entry right, and
  /// asking layer by layer makes one right per question until none is left.
  double recall_after(int questions) const {
    if (entries == 0) return 0.0;
    const int gained = questions < reachable ? questions : reachable;
    return static_cast<double>(right_at_start + gained) / entries;
  }
};

/// The Oracle as the bound sees it: the reply to a composed question about the true scene.
using OracleReply = std::function<Answer(const Question&)>;

/// The closure of the reachable entries from `start` (every target, concept and reference
/// tried in every layer). It is exact whenever every one-hot entry of `start` is right:
/// a right belief only narrows the composer's filters around its object, so right answers
/// stay right and the layers can be asked in any order. A wrong belief of f_v can make a
/// question land on another object; the closure then counts only answers that happen to
/// name the target's true state, and keeps every entry it gains. Under `all_known` a start
/// memory with no uncertain entry ends the dialog before it begins: nothing is reachable.
QuestionBound question_bound(const AttributeSchema& schema, const GraphMemory& start,
                             const Scene& truth, const std::vector<Box>& boxes, int image_width,
                             int image_height, DialogEnd dialog_end, const OracleReply& oracle,
                             ComposerOptions wording = {});

}  // namespace curio
