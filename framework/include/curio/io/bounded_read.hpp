// SPDX-License-Identifier: MIT
// curio/io/bounded_read.hpp: every file curio reads is a regular file of bounded size.
// A FIFO or a device (/dev/zero) given where a checkpoint, an image or a session belongs
// would block or be read for ever; a directory gives a misleading parse error.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace curio {

/// Limits by kind of file (docs/reliability.md lists them).
inline constexpr std::uintmax_t kMaxImageBytes = 256ull << 20;
inline constexpr std::uintmax_t kMaxCheckpointBytes = 1ull << 30;
inline constexpr std::uintmax_t kMaxDataFileBytes = 4ull << 30;  ///< scenes.json, CSVs, JSON

/// Throws curio::Error unless `path` is a regular file of at most `max_bytes`. The message
/// names the file as `what` and says what it should have been (`noun`): "checkpoint 'x' is a
/// directory, not a checkpoint"; "cannot read checkpoint 'x': No such file or directory".
void require_regular_file(const std::string& path, std::uintmax_t max_bytes,
                          const std::string& what, const std::string& noun);

/// The whole file (or its first `prefix` bytes when `prefix` > 0), after the same checks.
/// It never blocks on a named pipe (the file is opened non-blocking and refused unless
/// regular, checked on the open descriptor), and it stops at `max_bytes` even if the file
/// grows while it is read.
std::string read_regular_file(const std::string& path, std::uintmax_t max_bytes,
                              const std::string& what, const std::string& noun,
                              std::size_t prefix = 0);

/// A data file whole (a scenes.json, a CSV, a manifest, a training state): read_regular_file
/// with kMaxDataFileBytes. Every failure is a ConfigError located at the file, as "<path>:
/// cannot read file: No such file or directory" or "<path>: file '<path>' is a directory,
/// not a file curio reads". curio's one reader of whole files.
std::string read_file(const std::string& path);

}  // namespace curio
