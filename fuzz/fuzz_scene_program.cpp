// SPDX-License-Identifier: MIT
// Fuzzes the CLEVR readers and the program executor together: read_scene_file (scene_io.hpp,
// clevr schema), read_question_file (question_io.hpp), then execute_program (executor.hpp)
// for every question on every scene, as curio-oracle does.
//
// Input: the scene file, a line "#--questions--#", then the question file. Without the
// separator the whole input is tried as both (so a seed of either kind alone is useful).
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include <curio/clevr/executor.hpp>
#include <curio/core/question_io.hpp>
#include <curio/core/scene_io.hpp>
#include <curio/core/schema_io.hpp>

#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fz = curio::fuzz;
  static const std::shared_ptr<const curio::AttributeSchema> schema = curio::load_schema("clevr");
  const std::string input(reinterpret_cast<const char*>(data), size);
  const auto parts = fz::split(input, "\n#--questions--#\n", 2);
  const auto scenes_path = fz::scratch_dir() / "scenes.json";
  const auto questions_path = fz::scratch_dir() / "questions.json";
  fz::write_file(scenes_path, parts[0]);
  fz::write_file(questions_path, parts.size() > 1 ? parts[1] : parts[0]);

  curio::SceneFile scenes;
  std::vector<curio::ClevrQuestion> questions;
  const bool have_scenes = fz::expect_curio_errors(
      "read_scene_file", [&] { scenes = curio::read_scene_file(scenes_path.string(), schema); });
  const bool have_questions = fz::expect_curio_errors("read_question_file", [&] {
    questions = curio::read_question_file(questions_path.string());
  });
  if (!have_scenes || !have_questions) return 0;

  // Bounded, so that a large valid input stays fast; mutations explore the first few.
  const size_t n_scenes = std::min<size_t>(scenes.scenes.size(), 16);
  const size_t n_questions = std::min<size_t>(questions.size(), 64);
  for (size_t s = 0; s < n_scenes; ++s)
    for (size_t q = 0; q < n_questions; ++q) {
      fz::expect_curio_errors("execute_program", [&] {
        const curio::Answer a = curio::execute_program(questions[q].program, scenes.scenes[s]);
        (void)a.text();
      });
    }
  return 0;
}
