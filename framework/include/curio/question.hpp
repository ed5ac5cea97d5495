// SPDX-License-Identifier: MIT
// curio/question.hpp: what a policy chooses and the question the engine composes from it.
#pragma once

#include <string>

#include <curio/program.hpp>
#include <curio/scene.hpp>
#include <curio/spatial.hpp>

namespace curio {

/// A policy's action: ask about concept `concept_index` of object `target`, optionally
/// grounded on object `reference` (-1: a zero-hop question).
struct QuestionChoice {
  int target = 0;
  int concept_index = 0;
  int reference = -1;

  bool one_hop() const { return reference >= 0; }
  bool operator==(const QuestionChoice& o) const {
    return target == o.target && concept_index == o.concept_index && reference == o.reference;
  }
};

/// A composed question: the choice, its English text and its program, plus the spatial
/// words the composer derived from the boxes.
struct Question {
  QuestionChoice choice;
  std::string text;
  Program program;
  Position position = Position::none;  ///< P of the target (zero-hop only)
  Relation relation = Relation::left;  ///< R from target to reference (one-hop only)
  bool closest = false;                ///< L (one-hop only)
};

/// The Oracle's three kinds of reply.
enum class ReplyKind : int { answer = 0, ambiguous_question = 1, invalid_question = 2 };

inline const char* reply_kind_name(ReplyKind k) {
  static const char* const names[] = {"answer", "ambiguous_question", "invalid_question"};
  return names[static_cast<int>(k)];
}

/// An Oracle reply. For kind == answer, `value` is CLEVR's answer string ("yes"/"no", a
/// decimal count, or a state name); for a query_<concept> program, `concept_index` and
/// `state` locate the state in the schema (else both are -1).
struct Answer {
  ReplyKind kind = ReplyKind::invalid_question;
  std::string value;
  int concept_index = -1;
  int state = -1;

  bool valid() const { return kind == ReplyKind::answer; }
  /// What CLEVR-style output prints: the value, or the reply kind's name.
  std::string text() const { return valid() ? value : reply_kind_name(kind); }
};

}  // namespace curio
