// SPDX-License-Identifier: MIT
// curio/core/composer.hpp: turns a policy's choice into an English question and its
// program, from the agent's own beliefs (docs/semantics.md, Question composition).
#pragma once

#include <vector>

#include <curio/beliefs.hpp>
#include <curio/box.hpp>
#include <curio/policy.hpp>
#include <curio/question.hpp>
#include <curio/schema.hpp>

namespace curio {

/// The choices of wording that the paper leaves to a reading of its templates.
struct ComposerOptions {
  /// false (curio's default): the target's description leaves out the concept being asked.
  /// true: every concept the memory holds one-hot is a word of the description, the asked one
  /// too, as the appendix's template fills all four slots ("What shape is the <P> <Z> <C> <M>
  /// <S>?"); a wrong visual belief about the asked concept then misleads the Oracle.
  bool describe_asked_concept = false;
};

/// Zero-hop:  "What <a> is the <P> <known adjectives of k> <noun of k | thing>?"
///   scene -> [leftmost|rightmost|closest|farthest] -> filter_<c>[state] for each one-hot
///   concept c != a of k (adjective order; c == a too with describe_asked_concept) -> unique ->
///   query_<a>
/// One-hop:   "What <a> is the [closest] <k's words> that is <R> the <j's words>?"
///   scene -> filter_<c>[state] for each one-hot concept of j -> unique -> relate[R]
///   -> [closest_to(., unique_j)] -> filters of k (c != a) -> unique -> query_<a>
/// where P, R and L come from the boxes (curio/spatial.hpp). Composition is deterministic.
class BeliefComposer final : public QuestionComposer {
 public:
  /// Points the composer at one image's beliefs and boxes; both must outlive its use.
  void bind(const AttributeSchema& schema, const GraphMemory& memory, const std::vector<Box>& boxes,
            int image_width, int image_height, ComposerOptions options = {});

  /// Composes the question for `choice`; throws curio::Error on out-of-range indices or a
  /// reference equal to the target.
  const Question& compose(const QuestionChoice& choice) override;

 private:
  void add_filters(int object, int skip_concept, int input);
  std::string describe(int object, int skip_concept) const;
  int push(const char* function, std::vector<int> inputs, std::vector<std::string> values = {});

  const AttributeSchema* schema_ = nullptr;
  const GraphMemory* memory_ = nullptr;
  const std::vector<Box>* boxes_ = nullptr;
  int width_ = 0, height_ = 0;
  ComposerOptions options_;
  Question question_;
};

/// The words of a relation in a question ("left of", "in front of", ...).
const char* relation_words(Relation r);

}  // namespace curio
