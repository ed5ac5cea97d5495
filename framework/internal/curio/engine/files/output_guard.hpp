// SPDX-License-Identifier: MIT
// curio/engine/files/output_guard.hpp: an output never lands on an input. Every tool that
// writes (curio-run, curio-train, curio-ask) names its outputs and its inputs and asks this
// guard before it writes anything.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace curio {

/// A path with the role it plays, for messages ("policies[0].params.checkpoint", "the
/// session file").
struct NamedPath {
  std::string role;
  std::string path;
  bool directory = false;  ///< a folder (a dataset, a results directory), else a file
};

/// An absolute path with links resolved as far as the path exists: two spellings of one
/// file ("./a/../b", a symlink) compare equal, and so does a path not made yet
/// ("new/../file" and "file").
std::filesystem::path resolved_path(const std::string& path);

/// Whether two paths are one file: the same inode (a hard link, a symlink to it) when both
/// exist, else the same resolved_path (which also matches a file not made yet).
bool same_file(const std::string& a, const std::string& b);

/// Refuses, before any work, an output that would overwrite or sit inside an input: an
/// output file that is an input file (the same file by path, symlink or hard link) or lies
/// in an input folder, and an output folder that is, holds or lies in an input. Throws
/// curio::Error naming both paths and their roles: "the output R (P) is R2 (P2), an input of
/// <reader>; ...".
void refuse_outputs_on_inputs(const std::vector<NamedPath>& outputs,
                              const std::vector<NamedPath>& inputs,
                              const std::string& reader = "the run");

}  // namespace curio
