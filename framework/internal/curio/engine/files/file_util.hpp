// SPDX-License-Identifier: MIT
// curio/engine/files/file_util.hpp: whole-file writes (temporary name, then rename); reads are
// curio/io/bounded_read.hpp's read_file.
#pragma once

#include <string>

namespace curio {

/// Writes `bytes` to `path` via a temporary file in the same directory and a rename, so a
/// reader never sees a half-written file. Creates parent directories. Throws curio::Error.
/// The message names the path and the cause ("No space left on device (the disk or quota is
/// full)"), and a failed write leaves no temporary file.
void write_file_atomic(const std::string& path, const std::string& bytes);

/// Removes the "<file>.tmp.<pid>" files that writers killed mid-write left below `dir`;
/// returns how many. A resumed run calls it before it trusts what the directory holds.
int remove_stale_temporaries(const std::string& dir);

/// A directory written under a temporary sibling name and renamed into place by commit(),
/// so that readers never see half a dataset; without commit() the staging copy is removed.
/// The target follows curio/engine/files/output_dir.hpp: it must be absent or empty, or (with
/// `force`) an earlier output of the same kind; the constructor checks this before any
/// work and commit() checks it again.
class StagingDirectory {
 public:
  /// Creates a new `<target>.partial.<pid>[.<n>]` beside the target. `kind` names the
  /// output ("dataset"), `option` the command-line option that named the target.
  StagingDirectory(std::string target, std::string kind, bool force, std::string option = "--out");
  ~StagingDirectory();
  StagingDirectory(const StagingDirectory&) = delete;
  StagingDirectory& operator=(const StagingDirectory&) = delete;

  /// Where to write meanwhile.
  const std::string& path() const { return staging_; }
  /// Moves the staged directory to `target`, replacing an owned earlier output only when
  /// `force` was given. Throws curio::Error.
  void commit();

 private:
  std::string target_, kind_, option_, staging_;
  bool force_ = false;
  bool committed_ = false;
};

/// SHA-256 of a file's bytes as 64 hex digits (plug-in identities in manifests).
std::string sha256_file(const std::string& path);
/// SHA-256 of bytes in memory, as 64 hex digits (checksums of state files).
std::string sha256_hex(const std::string& bytes);

}  // namespace curio
