// SPDX-License-Identifier: MIT
// core/question_io.cpp: CLEVR 1.0 question files (official and generator layouts).
//
// Decisions where the formats differ (docs/semantics.md, Question files):
// - a node's name is "function" (official) or "type" (generator); when both are present they
//   must agree. Literal arguments are "value_inputs" or "side_inputs"; "inputs" and the
//   literal list may be omitted (empty). "_output" traces are ignored.
// - inputs must name earlier nodes (checked here, so the error points into the file).
// - "answer" may be a string or the generator's native value: true/false become "yes"/"no",
//   integers their decimal text.
// - "question_index" defaults to the question's position in the list; "image_index" is
//   required; "image_filename" and "question" are optional strings.
#include <curio/core/question_io.hpp>
#include <curio/io/bounded_read.hpp>

#include "core/json_util.hpp"

namespace curio {

namespace {

using json_util::Field;

ProgramNode parse_node(const Field& f, int index) {
  f.expect_object();
  ProgramNode node;
  const std::optional<Field> function = f.find("function");
  const std::optional<Field> type = f.find("type");
  if (function) {
    node.function = function->get_string();
    if (type && type->get_string() != node.function)
      throw f.error("'function' is '" + node.function + "' but 'type' is '" + type->get_string() +
                    "'");
  } else if (type) {
    node.function = type->get_string();
  } else {
    throw f.error("missing field 'function' (or 'type')");
  }
  if (node.function.empty()) {
    const Field& name = function ? *function : *type;
    throw name.error("empty function name");
  }

  if (auto inputs = f.find("inputs")) {
    node.inputs.reserve(inputs->size());
    for (std::size_t k = 0; k < inputs->size(); ++k) {
      const Field in = (*inputs)[k];
      const int i = in.get_int();
      if (i < 0 || i >= index)
        throw in.error("input " + std::to_string(i) + " is not an earlier node (this is node " +
                       std::to_string(index) + ")");
      node.inputs.push_back(i);
    }
  }
  std::optional<Field> values = f.find("value_inputs");
  if (!values) values = f.find("side_inputs");
  if (values) {
    node.value_inputs.reserve(values->size());
    for (std::size_t k = 0; k < values->size(); ++k)
      node.value_inputs.push_back((*values)[k].get_string());
  }
  return node;
}

std::string parse_answer(const Field& f) {
  const auto& j = f.json();
  if (j.is_string()) return j.get<std::string>();
  if (j.is_boolean()) return j.get<bool>() ? "yes" : "no";
  if (j.is_number_integer()) return std::to_string(j.get<long long>());
  throw f.error(std::string("expected a string, boolean or integer answer, got ") +
                json_util::type_name(j));
}

ClevrQuestion parse_question(const Field& f, int position) {
  f.expect_object();
  ClevrQuestion q;
  if (auto index = f.find("question_index"))
    q.question_index = index->get_int();
  else
    q.question_index = position;
  q.image_index = f.at("image_index").get_int();
  if (auto name = f.find("image_filename")) q.image_filename = name->get_string();
  if (auto text = f.find("question")) q.question = text->get_string();
  const Field program = f.at("program");
  q.program.reserve(program.size());
  for (std::size_t n = 0; n < program.size(); ++n)
    q.program.push_back(parse_node(program[n], static_cast<int>(n)));
  if (q.program.empty()) throw program.error("empty program");
  if (auto answer = f.find("answer")) q.answer = parse_answer(*answer);
  return q;
}

}  // namespace

std::vector<ClevrQuestion> parse_question_json(const std::string& bytes,
                                               const std::string& source_name) {
  const json_util::Json doc = json_util::parse(bytes, source_name);
  const Field root(doc, source_name);
  root.expect_object();
  const Field questions = root.at("questions");
  std::vector<ClevrQuestion> out;
  out.reserve(questions.size());
  for (std::size_t i = 0; i < questions.size(); ++i)
    out.push_back(parse_question(questions[i], static_cast<int>(i)));
  return out;
}

std::vector<ClevrQuestion> read_question_file(const std::string& path) {
  return parse_question_json(read_file(path), path);
}

}  // namespace curio
