// SPDX-License-Identifier: MIT
// curio/core/question_io.hpp: CLEVR 1.0 question files.
#pragma once

#include <string>
#include <vector>

#include <curio/program.hpp>

namespace curio {

/// One question of a CLEVR question file.
struct ClevrQuestion {
  int question_index = 0;
  int image_index = 0;
  std::string image_filename;
  std::string question;  ///< text (may be empty)
  Program program;
  std::string answer;  ///< CLEVR's answer string, empty when the file has none
};

/// Parses {"info": ..., "questions": [...]}. Programs use "function" (or the generator's
/// "type") with "inputs" and "value_inputs" (or "side_inputs"). Located ConfigErrors.
std::vector<ClevrQuestion> read_question_file(const std::string& path);
std::vector<ClevrQuestion> parse_question_json(const std::string& bytes,
                                               const std::string& source_name);

}  // namespace curio
