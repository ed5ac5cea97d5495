// SPDX-License-Identifier: MIT
// curio/engine/files/output_dir.hpp: the rules every tool follows for the directories it writes.
//
// - A tool writes only into a directory that is new, empty, or one it wrote before (it
//   carries curio's owner marker). It never deletes a directory it did not create.
// - Replacing an earlier output needs --force, and then only if curio wrote it.
// - One writer per directory: the writer holds an flock on a lock file that names it (pid,
//   host, tool); a second writer is refused, and a lock file whose writer died (the kernel
//   dropped its flock) is taken over with a warning. Two starters cannot both win.
// - Writability is proven before any work: taking the lock writes a file there.
#pragma once

#include <string>

namespace curio {

/// Name of the marker file a curio tool leaves in every directory it owns. Its content
/// names the kind of output ("dataset", "results", "training"), so that --force of one
/// tool never replaces another tool's output.
inline constexpr const char* kOwnerMarker = ".curio-owner";
/// Name of the lock file inside a directory being written.
inline constexpr const char* kLockFile = ".curio.lock";

/// What the target of an output option holds now.
enum class OutputState { absent, empty, owned, foreign };

/// Classifies `dir` for output of `kind`. A file (not a directory) counts as foreign.
OutputState inspect_output_directory(const std::string& dir, const std::string& kind);

/// Throws curio::Error (naming `option` and `dir`) unless `dir` may be written as output
/// of `kind`: absent or empty always; owned (same kind) only with `force`; foreign never.
void check_output_directory(const std::string& dir, const std::string& kind, bool force,
                            const std::string& option);

/// Writes the owner marker of `kind` into `dir` (which must exist).
void mark_output_directory(const std::string& dir, const std::string& kind);

/// Empties a directory that `check_output_directory` accepted with force: removes every
/// entry of an owned directory except the lock file. Refuses (throws) anything else.
void clear_owned_directory(const std::string& dir, const std::string& kind);

/// An exclusive claim on a directory for one process. The constructor creates the
/// directory (and parents) when absent, then takes an flock on its lock file; it throws
/// curio::Error naming the holder when another process has it, or when the directory
/// cannot be written. The destructor removes the lock file, then lets go.
class DirectoryLock {
 public:
  DirectoryLock(std::string dir, const std::string& tool);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

  const std::string& directory() const { return dir_; }

 private:
  std::string dir_, path_;
  int fd_ = -1;
};

/// Who is writing `dir` now ("curio-run (pid 12 on host since ...)"), or "" when no one
/// holds its lock.
std::string directory_writer(const std::string& dir);

}  // namespace curio
