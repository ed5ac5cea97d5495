// SPDX-License-Identifier: MIT
// Question composition from beliefs (curio/core/composer.hpp).
#include <curio/core/composer.hpp>

#include <curio/errors.hpp>

namespace curio {
namespace {

std::string spoken(const std::string& state) {
  std::string s = state;
  for (char& ch : s)
    if (ch == '_') ch = ' ';
  return s;
}

}  // namespace

const char* relation_words(Relation r) {
  switch (r) {
    case Relation::left: return "left of";
    case Relation::right: return "right of";
    case Relation::front: return "in front of";
    case Relation::behind: return "behind";
  }
  return "";
}

void BeliefComposer::bind(const AttributeSchema& schema, const GraphMemory& memory,
                          const std::vector<Box>& boxes, int image_width, int image_height,
                          ComposerOptions options) {
  options_ = options;
  schema_ = &schema;
  memory_ = &memory;
  boxes_ = &boxes;
  width_ = image_width;
  height_ = image_height;
}

int BeliefComposer::push(const char* function, std::vector<int> inputs,
                         std::vector<std::string> values) {
  question_.program.push_back({function, std::move(inputs), std::move(values)});
  return static_cast<int>(question_.program.size()) - 1;
}

void BeliefComposer::add_filters(int object, int skip_concept, int input) {
  for (int c = 0; c < schema_->num_concepts(); ++c) {
    if (c == skip_concept) continue;
    const int state = memory_->known_state(object, c);
    if (state < 0) continue;
    input = push(("filter_" + schema_->concepts[c].name).c_str(), {input},
                 {schema_->concepts[c].states[state]});
  }
}

std::string BeliefComposer::describe(int object, int skip_concept) const {
  std::string words;
  for (int c = 0; c < schema_->num_concepts(); ++c) {
    if (c == skip_concept || c == schema_->noun) continue;
    const int state = memory_->known_state(object, c);
    if (state >= 0) words += spoken(schema_->concepts[c].states[state]) + " ";
  }
  const int noun_state = schema_->noun >= 0 && schema_->noun != skip_concept
                             ? memory_->known_state(object, schema_->noun)
                             : -1;
  words += noun_state >= 0 ? spoken(schema_->concepts[schema_->noun].states[noun_state]) : "thing";
  return words;
}

const Question& BeliefComposer::compose(const QuestionChoice& choice) {
  if (!schema_ || !memory_ || !boxes_) throw Error("BeliefComposer: compose() before bind()");
  const int k = choice.target, a = choice.concept_index, j = choice.reference;
  const int n = memory_->num_objects();
  if (k < 0 || k >= n || a < 0 || a >= schema_->num_concepts() || j >= n || j == k ||
      (j < 0 && j != -1))
    throw Error("invalid question choice (target " + std::to_string(k) + ", concept " +
                std::to_string(a) + ", reference " + std::to_string(j) + ") for " +
                std::to_string(n) + " objects and " + std::to_string(schema_->num_concepts()) +
                " concepts");
  question_.choice = choice;
  question_.program.clear();
  question_.position = Position::none;
  question_.relation = Relation::left;
  question_.closest = false;
  const std::string& concept_name = schema_->concepts[a].name;
  // The concept the target's words and filters leave out (-1: none).
  const int unsaid = options_.describe_asked_concept ? -1 : a;
  const int scene = push("scene", {});
  if (j < 0) {
    question_.position = absolute_position(*boxes_, k);
    int input = scene;
    if (question_.position != Position::none)
      input = push(position_name(question_.position), {scene});
    add_filters(k, unsaid, input);
    const int unique = push("unique", {static_cast<int>(question_.program.size()) - 1});
    push(("query_" + concept_name).c_str(), {unique});
    std::string p = position_word(question_.position);
    question_.text = "What " + spoken(concept_name) + " is the " + (p.empty() ? "" : p + " ") +
                     describe(k, unsaid) + "?";
    return question_;
  }
  const Box& tb = (*boxes_)[k];
  const Box& rb = (*boxes_)[j];
  question_.relation = relation_between(tb, rb, width_, height_);
  question_.closest = is_closest_in_relation(*boxes_, k, j, question_.relation);
  add_filters(j, -1, scene);
  const int ref = push("unique", {static_cast<int>(question_.program.size()) - 1});
  int input = push("relate", {ref}, {relation_name(question_.relation)});
  if (question_.closest) input = push("closest_to", {input, ref});
  add_filters(k, unsaid, input);
  const int unique = push("unique", {static_cast<int>(question_.program.size()) - 1});
  push(("query_" + concept_name).c_str(), {unique});
  question_.text = "What " + spoken(concept_name) + " is the " +
                   (question_.closest ? "closest " : "") + describe(k, unsaid) + " that is " +
                   relation_words(question_.relation) + " the " + describe(j, -1) + "?";
  return question_;
}

}  // namespace curio
