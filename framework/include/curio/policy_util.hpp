// SPDX-License-Identifier: MIT
// curio/policy_util.hpp: quantities heuristic policies share (entropies, spatial affinity,
// the questions an image's Oracle has refused).
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_set>
#include <vector>

#include <curio/beliefs.hpp>
#include <curio/box.hpp>
#include <curio/param_table.hpp>
#include <curio/params.hpp>
#include <curio/policy.hpp>
#include <curio/spatial.hpp>

namespace curio {

/// H(p_k^a) / log(n_a): 1 for a uniform belief, 0 for a one-hot one.
inline double normalized_entropy(const GraphMemory& m, int k, int a) {
  const int n = m.beliefs().num_states(a);
  return n > 1 ? m.entropy(k, a) / std::log(static_cast<double>(n)) : 0.0;
}

/// How much asking about entry (k, a) can still teach: its normalised entropy, and, with
/// `question_vision`, for an entry the visual system set one-hot (f_v), the normalised
/// entropy of the visual belief it was made from, so that a policy may verify what it saw
/// (a wrong bottom-up belief is otherwise permanent). An answered entry gives 0.
inline double target_uncertainty(const RoundState& s, int k, int a, bool question_vision) {
  const GraphMemory& m = *s.memory;
  if (!m.is_one_hot(k, a)) return normalized_entropy(m, k, a);
  if (!question_vision || s.visual == nullptr || m.source(k, a) != BeliefSource::bottom_up)
    return 0.0;
  const int n = s.visual->num_states(a);
  return n > 1 ? s.visual->entropy(k, a) / std::log(static_cast<double>(n)) : 0.0;
}

/// Mean normalised entropy of object k over concepts: 0 when everything about it is known.
inline double object_uncertainty(const GraphMemory& m, int k) {
  double s = 0.0;
  for (int a = 0; a < m.num_concepts(); ++a) s += normalized_entropy(m, k, a);
  return m.num_concepts() ? s / m.num_concepts() : 0.0;
}

/// The largest box-centre distance between two objects of the image (0 for one object).
inline double max_center_distance(const std::vector<Box>& boxes) {
  double d = 0.0;
  for (size_t i = 0; i < boxes.size(); ++i)
    for (size_t j = i + 1; j < boxes.size(); ++j)
      d = std::max(d, center_distance(boxes[i], boxes[j]));
  return d;
}

/// The paper's spatial affinity exp(-d_kj / d_max) (1 when d_max is 0).
inline double spatial_affinity(const std::vector<Box>& boxes, int k, int j, double d_max) {
  return d_max > 0 ? std::exp(-center_distance(boxes[k], boxes[j]) / d_max) : 1.0;
}

/// The questions the Oracle has refused (ambiguous or invalid) on the current image. The
/// Oracle runs a question's program on the true scene, so a refused question is refused
/// again, however often it is asked. A greedy policy whose inputs barely change after a
/// refusal asks it again and again until the budget runs out; one that remembers its
/// refusals moves on. Clear it at begin_image(), feed it every observe().
class RefusedQuestions {
 public:
  void clear() { texts_.clear(); }
  void observe(const RoundOutcome& outcome) {
    if (outcome.question != nullptr && outcome.answer != nullptr && !outcome.answer->valid())
      texts_.insert(outcome.question->text);
  }
  /// Whether `question` was refused before on this image.
  bool refused(const Question& question) const { return texts_.count(question.text) > 0; }
  /// Whether `choice`, worded from this round's memory, is a question refused before.
  bool refused(const RoundState& s, const QuestionChoice& choice) const {
    if (texts_.empty() || s.composer == nullptr) return false;
    return refused(s.composer->compose(choice));
  }
  size_t size() const { return texts_.size(); }

 private:
  std::unordered_set<std::string> texts_;
};

/// The two switches the entropy baselines share (entropy, entropy_context): their params,
/// declared and read in one place.
struct EntropySwitches {
  bool question_vision = false;  ///< also ask about entries f_v set (target_uncertainty)
  bool skip_refused = false;     ///< draw again when the drawn question was refused before

  /// Declares the two params in a plug-in's table, bound to this object's members.
  void declare(ParamTable& params) {
    params.boolean("question_vision", &question_vision,
                   "also ask about entries the visual system set, weighted by its belief's "
                   "entropy");
    params.boolean("skip_refused", &skip_refused,
                   "draw again (up to 16 times) when the drawn question was refused before "
                   "on this image (curio::RefusedQuestions)");
  }
};

}  // namespace curio
