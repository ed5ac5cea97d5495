// SPDX-License-Identifier: MIT
// Shared pieces of curio's libFuzzer targets: a scratch directory per process, input
// splitting, and the rule for what counts as a finding.
//
// The readers under test promise to report bad input as curio::Error (ConfigError for files,
// with a location). So a curio::Error is the expected outcome of a bad input; any other
// exception escaping a reader is a finding, as are crashes, sanitizer reports and hangs.
#pragma once

#include <unistd.h>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <typeinfo>
#include <utility>
#include <vector>

#include <cxxabi.h>

#include <curio/errors.hpp>

namespace curio::fuzz {

namespace fs = std::filesystem;

/// A directory of this process's own, made on first use and removed at normal exit.
/// Per process, so that `-fork=N` / `-jobs=N` workers never share files.
inline const fs::path& scratch_dir() {
  static const fs::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/curio-fuzz-XXXXXX";
    if (!mkdtemp(pattern.data())) {
      std::perror("curio-fuzz: mkdtemp");
      std::abort();
    }
    static const std::string keep = pattern;
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(keep, ec);
    });
    return fs::path(pattern);
  }();
  return dir;
}

inline void write_file(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    std::fprintf(stderr, "curio-fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
}

/// Splits `input` at each occurrence of `separator` (at most `max_parts` parts; the last
/// part keeps any further separators).
inline std::vector<std::string> split(const std::string& input, const std::string& separator,
                                      size_t max_parts) {
  std::vector<std::string> parts;
  size_t from = 0;
  while (parts.size() + 1 < max_parts) {
    const size_t at = input.find(separator, from);
    if (at == std::string::npos) break;
    parts.push_back(input.substr(from, at - from));
    from = at + separator.size();
  }
  parts.push_back(input.substr(from));
  return parts;
}

inline std::string type_name(const std::type_info& t) {
  int status = 0;
  char* name = abi::__cxa_demangle(t.name(), nullptr, nullptr, &status);
  std::string out = status == 0 && name ? name : t.name();
  std::free(name);
  return out;
}

/// The reader running now, for the terminate handler's message.
inline const char*& current_reader() {
  static const char* name = "a reader";
  return name;
}

/// Runs `f`; a curio::Error is the documented way to reject the input and is swallowed.
/// Anything else is deliberately not caught: with no handler on the stack, the C++ runtime
/// calls std::terminate before unwinding, so the abort's stack trace (libFuzzer saves the
/// input) still shows where the exception was thrown.
template <class F>
bool expect_curio_errors(const char* what, F&& f) {
  static const bool installed = [] {
    std::set_terminate([] {
      std::string type = "an unknown type", message;
      if (const std::exception_ptr e = std::current_exception()) {
        try {
          std::rethrow_exception(e);
        } catch (const std::exception& x) {
          type = type_name(typeid(x));
          message = x.what();
        } catch (...) {}
      }
      std::fprintf(stderr,
                   "curio-fuzz: FINDING: %s let a non-curio exception escape: %s: %s\n"
                   "curio-fuzz: the stack below shows where it was thrown\n",
                   current_reader(), type.c_str(), message.c_str());
      std::abort();
    });
    return true;
  }();
  (void)installed;
  current_reader() = what;
  try {
    std::forward<F>(f)();
    return true;
  } catch (const curio::Error&) {
    return false;
  }
}

/// Aborts with a message when a documented property of a reader does not hold.
inline void check(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "curio-fuzz: FINDING: %s\n", what);
  std::abort();
}

}  // namespace curio::fuzz
