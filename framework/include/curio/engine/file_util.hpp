// SPDX-License-Identifier: MIT
// curio/engine/file_util.hpp: whole-file writes (temporary name, then rename) and reads.
#pragma once

#include <string>

namespace curio {

/// Writes `bytes` to `path` via a temporary file in the same directory and a rename, so a
/// reader never sees a half-written file. Creates parent directories. Throws curio::Error.
void write_file_atomic(const std::string& path, const std::string& bytes);

/// The whole file; throws curio::Error naming the path when it cannot be read.
std::string read_file(const std::string& path);

/// A directory written under a temporary sibling name and renamed into place by commit(),
/// so that readers never see half a dataset; without commit() it is removed.
class StagingDirectory {
 public:
  /// Creates `<target>.partial.<pid>` (emptied first).
  explicit StagingDirectory(std::string target);
  ~StagingDirectory();
  StagingDirectory(const StagingDirectory&) = delete;
  StagingDirectory& operator=(const StagingDirectory&) = delete;

  /// Where to write meanwhile.
  const std::string& path() const { return staging_; }
  /// Replaces `target` (if any) with the staged directory. Throws curio::Error.
  void commit();

 private:
  std::string target_, staging_;
  bool committed_ = false;
};

/// SHA-256 of a file's bytes as 64 hex digits (plug-in identities in manifests).
std::string sha256_file(const std::string& path);

}  // namespace curio
