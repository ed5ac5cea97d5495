// SPDX-License-Identifier: MIT
// curio/errors.hpp: the exception types that may cross the plug-in boundary.
#pragma once

#include <stdexcept>
#include <string>

#define CURIO_API __attribute__((visibility("default")))

namespace curio {

/// Base of every curio error. what() is one complete line, ready to print.
class CURIO_API Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A bad experiment file, parameter or data file. Carries its location when known;
/// what() reads "file:line:column: message" (parts omitted when unknown).
class CURIO_API ConfigError : public Error {
 public:
  explicit ConfigError(const std::string& message) : Error(message), message_(message) {}
  ConfigError(std::string file, int line, int column, const std::string& message)
      : Error(format(file, line, column, message)),
        file_(std::move(file)),
        line_(line),
        column_(column),
        message_(message) {}

  const std::string& file() const { return file_; }
  int line() const { return line_; }                       ///< 1-based; 0 when unknown
  int column() const { return column_; }                   ///< 1-based; 0 when unknown
  const std::string& message() const { return message_; }  ///< without the location

  static std::string format(const std::string& file, int line, int column,
                            const std::string& message) {
    std::string where = file;
    if (line > 0) where += ":" + std::to_string(line);
    if (line > 0 && column > 0) where += ":" + std::to_string(column);
    return where.empty() ? message : where + ": " + message;
  }

 private:
  std::string file_;
  int line_ = 0;
  int column_ = 0;
  std::string message_;
};

/// A shared object that could not be used as a plug-in; what() names the path and reason.
class CURIO_API PluginLoadError : public Error {
 public:
  PluginLoadError(std::string path, const std::string& reason)
      : Error(reason), path_(std::move(path)) {}
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// An exception thrown inside a plug-in, re-thrown by the host with the plug-in's name.
class CURIO_API PluginError : public Error {
 public:
  PluginError(std::string plugin, const std::string& message)
      : Error("plug-in '" + plugin + "': " + message), plugin_(std::move(plugin)) {}
  const std::string& plugin() const { return plugin_; }

 private:
  std::string plugin_;
};

}  // namespace curio
