// SPDX-License-Identifier: MIT
// curio-oracle: answers every question of a CLEVR question file on its scene, one JSON line each.
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <unordered_map>

#include <CLI/CLI.hpp>

#include <curio/engine/config/tool.hpp>
#include <nlohmann/json.hpp>

#include <curio/clevr/executor.hpp>
#include <curio/core/question_io.hpp>
#include <curio/core/scene_io.hpp>
#include <curio/core/schema_io.hpp>
#include <curio/errors.hpp>

namespace {

struct Options {
  std::string scenes;
  std::string questions;
  std::string out;
  std::string schema = "clevr";
};

std::string answer_lines(const Options& opt) {
  const auto schema = curio::load_schema(opt.schema);
  const curio::SceneFile scenes = curio::read_scene_file(opt.scenes, schema);
  std::unordered_map<int, const curio::Scene*> by_index;
  for (std::size_t s = 0; s < scenes.scenes.size(); ++s) {
    const curio::Scene& scene = scenes.scenes[s];
    if (!by_index.emplace(scene.image_index, &scene).second)
      throw curio::ConfigError(opt.scenes + ": scenes[" + std::to_string(s) + "]: image_index " +
                               std::to_string(scene.image_index) +
                               " is used by an earlier scene too");
  }
  const std::vector<curio::ClevrQuestion> questions = curio::read_question_file(opt.questions);

  std::string out;
  out.reserve(questions.size() * 48);
  for (std::size_t q = 0; q < questions.size(); ++q) {
    const curio::ClevrQuestion& question = questions[q];
    const std::string where = opt.questions + ": questions[" + std::to_string(q) +
                              "] (question_index " + std::to_string(question.question_index) + ")";
    auto it = by_index.find(question.image_index);
    if (it == by_index.end())
      throw curio::ConfigError(where + ": no scene with image_index " +
                               std::to_string(question.image_index) + " in " + opt.scenes);
    curio::Answer answer;
    try {
      answer = curio::execute_program(question.program, *it->second);
    } catch (const curio::Error& e) {
      throw curio::Error(where + ": " + e.what());
    }
    out += "{\"question_index\": " + std::to_string(question.question_index) +
           ", \"answer\": " + nlohmann::json(answer.text()).dump() + "}\n";
  }
  return out;
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename, so
/// that a reader never sees a half-written file and a failed run leaves the old file alone.
void write_whole_file(const std::string& path, const std::string& bytes) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const fs::path tmp = dir / ("." + target.filename().string() + ".tmp-" +
                              std::to_string(static_cast<long>(::getpid())));
  auto fail = [&](const std::string& what) {
    const std::string reason = std::strerror(errno);
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw curio::Error("cannot write '" + path + "': " + what + ": " + reason);
  };
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) fail("cannot create " + tmp.string());
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() &&
                       std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  if (std::fclose(f) != 0 || !written) fail("write failed");
  if (std::rename(tmp.c_str(), path.c_str()) != 0) fail("rename failed");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Answers every question of a CLEVR 1.0 question file with curio's program executor, on "
      "the scene whose image_index matches. Prints one JSON object per line: "
      "{\"question_index\": N, \"answer\": A}, where A is CLEVR's answer string or "
      "ambiguous_question / invalid_question.",
      "curio-oracle"};
  Options opt;
  app.add_option("--scenes", opt.scenes, "CLEVR scene file (JSON)")->required();
  app.add_option("--questions", opt.questions, "CLEVR question file (JSON)")->required();
  app.add_option("--out", opt.out, "write the answers to this file instead of stdout");
  app.add_option("--schema", opt.schema,
                 "attribute schema: a name (clevr, standard, ...) or a .yaml path")
      ->capture_default_str();
  app.set_version_flag("--version", curio::version_line("curio-oracle"));
  if (const int code = curio::parse_command_line(app, "curio-oracle", argc, argv); code >= 0)
    return code;

  try {
    const std::string lines = answer_lines(opt);
    if (opt.out.empty()) {
      std::cout << lines << std::flush;
      if (!std::cout) throw curio::Error("cannot write to standard output");
    } else {
      write_whole_file(opt.out, lines);
    }
  } catch (const std::exception& e) {
    std::cerr << "curio-oracle: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
