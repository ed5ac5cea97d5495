// SPDX-License-Identifier: MIT
// Helpers of the hostile-input suite: run a tool, snapshot a directory tree.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "support/tool_runner.hpp"

namespace curio::testing {

struct Outcome {
  int code = 0;
  std::string out;  ///< stdout and stderr together
};

/// Runs bin/<tool> with already-quoted arguments.
inline Outcome run_tool(const std::string& tool, const std::string& args,
                        const std::filesystem::path& scratch) {
  const ToolResult r =
      run_command(std::string(CURIO_TEST_BIN_DIR) + "/" + tool + " " + args, scratch / ".io");
  return {r.exit_code, r.all()};
}

/// Every regular file under `dir` with its bytes (to prove a tree unchanged).
inline std::map<std::string, std::string> snapshot(const std::filesystem::path& dir) {
  std::map<std::string, std::string> files;
  if (!std::filesystem::exists(dir)) return files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file())
      files[std::filesystem::relative(e.path(), dir).string()] = read_text(e.path());
  return files;
}

inline std::string q(const std::filesystem::path& p) { return shell_quote(p.string()); }

/// Writes `bytes` to `p`, creating its folders: the hostile tests' way to plant a file.
inline void write(const std::filesystem::path& p, const std::string& bytes) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << bytes;
}

/// A suite's scratch folder, /tmp/curio_<name>_<pid>, created, with a data cache of its own
/// (CURIO_CACHE_DIR), so that suites running side by side never share a rendered dataset.
inline std::filesystem::path suite_root(const std::string& name) {
  const std::filesystem::path root =
      std::filesystem::temp_directory_path() / ("curio_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(root);
  ::setenv("CURIO_CACHE_DIR", (root / "cache").c_str(), 1);
  return root;
}

}  // namespace curio::testing
