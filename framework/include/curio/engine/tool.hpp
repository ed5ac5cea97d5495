// SPDX-License-Identifier: MIT
// curio/engine/tool.hpp: what every curio command-line tool shares (logging, error exit).
#pragma once

#include <functional>
#include <string>

namespace curio {

/// Sets up the named spdlog loggers (curio.engine, curio.loader, curio.plugin, curio.data)
/// on stderr at `level` ("debug", "info", "warn", "error").
void setup_logging(const std::string& level);

/// What every tool's --version prints: "<tool> <curio version> (plug-in ABI <n>)".
std::string version_line(const char* tool);

/// "" when `text` is a plain decimal integer >= 0 that fits 64 bits, else what is wrong. For
/// seed options: "-1" would otherwise wrap to 18446744073709551615.
std::string unsigned_problem(const std::string& text);

/// Runs a tool's body: any exception becomes one line "<tool>: <message>" on stderr and
/// exit code 1; otherwise the body's return value.
int run_tool(const char* tool, const std::function<int()>& body);

}  // namespace curio
