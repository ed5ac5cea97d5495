// SPDX-License-Identifier: MIT
// Bounded reads of regular files (curio/io/bounded_read.hpp).
#include <curio/io/bounded_read.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include <curio/errors.hpp>

namespace curio {
namespace {

std::string kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a named pipe (FIFO)";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
  return "not a regular file";
}

std::string megabytes(std::uintmax_t bytes) { return std::to_string(bytes >> 20) + " MiB"; }

// An open descriptor of the file, checked; closes it on every failure.
class CheckedFile {
 public:
  CheckedFile(const std::string& path, std::uintmax_t max_bytes, const std::string& what,
              const std::string& noun)
      : name_(what + " '" + path + "'") {
    // O_NONBLOCK: opening a named pipe for reading would otherwise wait for a writer.
    fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) throw Error("cannot read " + name_ + ": " + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd_, &st) != 0) fail("cannot read " + name_ + ": " + std::strerror(errno));
    if (!S_ISREG(st.st_mode)) fail(name_ + " is " + kind_of(st.st_mode) + ", not " + noun);
    size_ = static_cast<std::uintmax_t>(st.st_size);
    if (size_ > max_bytes)
      fail(name_ + " is larger than " + megabytes(max_bytes) + ", not " + noun + " (" +
           megabytes(size_) + ")");
  }
  ~CheckedFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  CheckedFile(const CheckedFile&) = delete;
  CheckedFile& operator=(const CheckedFile&) = delete;
  [[noreturn]] void fail(const std::string& message) {
    ::close(fd_);
    fd_ = -1;
    throw Error(message);
  }
  int fd() const { return fd_; }
  std::uintmax_t size() const { return size_; }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  int fd_ = -1;
  std::uintmax_t size_ = 0;
};

}  // namespace

void require_regular_file(const std::string& path, std::uintmax_t max_bytes,
                          const std::string& what, const std::string& noun) {
  const CheckedFile file(path, max_bytes, what, noun);
}

std::string read_regular_file(const std::string& path, std::uintmax_t max_bytes,
                              const std::string& what, const std::string& noun,
                              std::size_t prefix) {
  CheckedFile file(path, max_bytes, what, noun);
  const std::uintmax_t limit = prefix > 0 ? std::min<std::uintmax_t>(prefix, max_bytes) : max_bytes;
  std::string bytes;
  bytes.reserve(static_cast<size_t>(std::min(file.size(), limit)));
  char buf[1 << 16];
  while (bytes.size() < limit) {
    const size_t want =
        static_cast<size_t>(std::min<std::uintmax_t>(sizeof buf, limit - bytes.size()));
    const ssize_t n = ::read(file.fd(), buf, want);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) file.fail("cannot read " + file.name() + ": " + std::strerror(errno));
    if (n == 0) return bytes;
    bytes.append(buf, static_cast<size_t>(n));
  }
  // Exactly at the limit: a whole read must have reached the end of the file.
  if (prefix == 0) {
    char probe;
    if (::read(file.fd(), &probe, 1) > 0)
      file.fail(file.name() + " grew past " + megabytes(max_bytes) + " while it was read");
  }
  return bytes;
}

std::string read_file(const std::string& path) {
  // The missing file is the common case: say it in the located form of the other input errors.
  struct stat st;
  if (::stat(path.c_str(), &st) != 0)
    throw ConfigError(path, 0, 0, std::string("cannot read file: ") + std::strerror(errno));
  try {
    return read_regular_file(path, kMaxDataFileBytes, "file", "a file curio reads");
  } catch (const ConfigError&) {
    throw;
  } catch (const Error& e) {
    throw ConfigError(e.what());
  }
}

}  // namespace curio
