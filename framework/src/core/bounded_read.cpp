// SPDX-License-Identifier: MIT
// Bounded reads of regular files (curio/core/bounded_read.hpp).
#include <curio/core/bounded_read.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <curio/errors.hpp>

namespace curio {
namespace {

std::string kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
  return "not a regular file";
}

std::string megabytes(std::uintmax_t bytes) { return std::to_string(bytes >> 20) + " MiB"; }

// Checks an open descriptor; returns the file's size.
std::uintmax_t check(int fd, const std::string& path, std::uintmax_t max_bytes,
                     const std::string& expected) {
  struct stat st {};
  if (::fstat(fd, &st) != 0)
    throw Error("cannot read '" + path + "': " + std::strerror(errno));
  if (!S_ISREG(st.st_mode))
    throw Error("'" + path + "' is " + kind_of(st.st_mode) + ", not " + expected);
  const auto size = static_cast<std::uintmax_t>(st.st_size);
  if (size > max_bytes)
    throw Error("'" + path + "' is " + megabytes(size) + ", larger than " + megabytes(max_bytes) +
                " (the limit for " + expected + ")");
  return size;
}

int open_nonblocking(const std::string& path) {
  // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw Error("cannot read '" + path + "': " + std::strerror(errno));
  return fd;
}

}  // namespace

void require_regular_file(const std::string& path, std::uintmax_t max_bytes,
                          const std::string& expected) {
  const int fd = open_nonblocking(path);
  try {
    check(fd, path, max_bytes, expected);
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
}

std::string read_regular_file(const std::string& path, std::uintmax_t max_bytes,
                              const std::string& expected) {
  const int fd = open_nonblocking(path);
  std::string bytes;
  try {
    bytes.reserve(static_cast<size_t>(check(fd, path, max_bytes, expected)));
    char buf[1 << 16];
    for (;;) {
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) throw Error("cannot read '" + path + "': " + std::strerror(errno));
      if (n == 0) break;
      bytes.append(buf, static_cast<size_t>(n));
      if (bytes.size() > max_bytes)
        throw Error("'" + path + "' grew past " + megabytes(max_bytes) + " while it was read");
    }
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
  return bytes;
}

}  // namespace curio
