// SPDX-License-Identifier: MIT
// The process-wide settings a plug-in can change (curio/engine/host/process_state.hpp).
#include <curio/engine/host/process_state.hpp>

#include <unistd.h>

#include <cerrno>
#include <clocale>
#include <cstring>
#include <locale>
#include <vector>

namespace curio {
namespace {

std::string c_locale_now() {
  const char* name = std::setlocale(LC_ALL, nullptr);
  return name ? name : "";
}

std::string working_directory() {
  std::vector<char> buf(4096);
  while (::getcwd(buf.data(), buf.size()) == nullptr) {
    if (errno != ERANGE || buf.size() > (1u << 20)) return "";
    buf.resize(buf.size() * 2);
  }
  return buf.data();
}

}  // namespace

ProcessState ProcessState::capture() {
  ProcessState s;
  s.c_locale_ = c_locale_now();
  s.cxx_locale_ = std::locale().name();
  s.cwd_ = working_directory();
  return s;
}

std::string ProcessState::restore() const {
  std::string changed;
  auto note = [&](const std::string& what) { changed += (changed.empty() ? "" : "; ") + what; };
  const std::string cxx = std::locale().name();
  if (cxx != cxx_locale_) {
    note("the C++ global locale (was '" + cxx_locale_ + "', now '" + cxx + "')");
    // std::locale::global also sets the C locale when the locale has a name.
    try {
      std::locale::global(std::locale(cxx_locale_.c_str()));
    } catch (const std::exception&) {
      std::locale::global(std::locale::classic());
    }
  }
  const std::string c = c_locale_now();
  if (c != c_locale_) {
    note("the locale (LC_ALL was '" + c_locale_ + "', now '" + c + "')");
    std::setlocale(LC_ALL, c_locale_.c_str());
  }
  const std::string cwd = working_directory();
  if (!cwd_.empty() && cwd != cwd_) {
    note("the working directory (was '" + cwd_ + "', now '" + cwd + "')");
    if (::chdir(cwd_.c_str()) != 0)
      note("which could not be put back: " + std::string(std::strerror(errno)));
  }
  return changed;
}

}  // namespace curio
