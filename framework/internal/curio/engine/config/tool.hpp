// SPDX-License-Identifier: MIT
// curio/engine/config/tool.hpp: what every curio command-line tool shares (logging, error exit).
#pragma once

#include <functional>
#include <string>

#include <curio/engine/config/run_errors.hpp>  // RunFailed, which run_tool maps to kExitRunFailed
#include <curio/errors.hpp>

namespace CLI {
class App;
}

namespace curio {

/// The exit codes of every curio tool (docs/cli.md).
enum ExitCode : int {
  kExitOk = 0,
  kExitBadInput = 1,      ///< a file, configuration or value the tool cannot use
  kExitUsage = 2,         ///< the command line itself: unknown option, missing argument
  kExitRunFailed = 3,     ///< the run went through, but some of its units failed
  kExitInterrupted = 130  ///< 128 + SIGINT (143 for SIGTERM): stopped; --resume continues
};

/// Parses the command line. Returns -1 to go on; otherwise the code to exit with: 0 after
/// --help or --version (printed), kExitUsage after a usage error, printed as one line
/// "<tool>: <what> (see <tool> --help)".
int parse_command_line(CLI::App& app, const char* tool, int argc, char** argv);

/// "unknown option '--treads'; did you mean '--threads'?" for the first token of the command
/// line that reads as an option and is none of `app`'s (or of the subcommand it names); ""
/// when every one is known. parse_command_line prints it in place of CLI11's message.
std::string unknown_option_problem(CLI::App& app, int argc, const char* const* argv);

/// SIGINT and SIGTERM end the tool at once with 128 + the signal and one line saying how to
/// go on ("--resume continues"). Every output is written whole (a temporary, then a rename),
/// so stopping anywhere loses only the unit in progress.
void exit_on_interrupt(const char* tool);
/// Called by the interrupt handler before it exits (async-signal-safe code only): how a
/// layer above says that what follows is the tool's own end. One hook; a second replaces it.
void set_interrupt_hook(void (*hook)());

/// Sets up the named spdlog loggers (curio.engine, curio.loader, curio.plugin, curio.data)
/// on stderr at `level` ("debug", "info", "warn", "error").
void setup_logging(const std::string& level);

/// What every tool's --version prints: "<tool> <curio version> (plug-in ABI <n>)".
std::string version_line(const char* tool);

/// "" when `text` is a plain decimal integer >= 0 that fits 64 bits, else what is wrong. For
/// seed options: "-1" would otherwise wrap to 18446744073709551615.
std::string unsigned_problem(const std::string& text);

/// Runs a tool's body: any exception becomes one line "<tool>: <message>" on stderr and
/// exit code 1 (kExitUsage for a CLI11 error thrown by the body); otherwise the body's
/// return value.
int run_tool(const char* tool, const std::function<int()>& body);

}  // namespace curio
