// SPDX-License-Identifier: MIT
// Shared tool plumbing (curio/engine/config/tool.hpp).
#include <curio/engine/config/tool.hpp>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <curio/core/yaml_reader.hpp>  // did_you_mean
#include <curio/version.hpp>

namespace curio {

void setup_logging(const std::string& level) {
  auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  const spdlog::level::level_enum lv = spdlog::level::from_str(level);
  for (const char* name : {"curio.engine", "curio.loader", "curio.plugin", "curio.data"}) {
    if (spdlog::get(name)) continue;
    auto logger = std::make_shared<spdlog::logger>(name, sink);
    logger->set_pattern("[%H:%M:%S] %n: %v");
    logger->set_level(lv);
    spdlog::register_logger(logger);
  }
  auto def = std::make_shared<spdlog::logger>("curio", sink);
  def->set_pattern("[%H:%M:%S] %v");
  def->set_level(lv);
  spdlog::set_default_logger(def);
}

namespace {

void add_option_names(const CLI::App& app, std::vector<std::string>& names) {
  for (const CLI::Option* o : app.get_options()) {
    for (const std::string& l : o->get_lnames()) names.push_back("--" + l);
    for (const std::string& s : o->get_snames()) names.push_back("-" + s);
  }
}

// A token that reads as an option name: "--word..." or "-x" (not "-1", not "-").
bool looks_like_option(const std::string& t) {
  if (t.size() > 2 && t[0] == '-' && t[1] == '-')
    return std::isalpha(static_cast<unsigned char>(t[2]));
  return t.size() == 2 && t[0] == '-' && std::isalpha(static_cast<unsigned char>(t[1]));
}

}  // namespace

std::string unknown_option_problem(CLI::App& app, int argc, const char* const* argv) {
  std::vector<std::string> names;
  add_option_names(app, names);
  for (int i = 1; i < argc; ++i) {  // the subcommand named on the line, if any
    bool found = false;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
      if (sub->get_name() == argv[i]) {
        add_option_names(*sub, names);
        found = true;
      }
    if (found) break;
  }
  for (int i = 1; i < argc; ++i) {
    const std::string token = argv[i];
    if (token == "--") break;
    if (!looks_like_option(token)) continue;
    const std::string name = token.substr(0, token.find('='));
    if (std::find(names.begin(), names.end(), name) != names.end()) continue;
    return "unknown option '" + name + "'" + did_you_mean(name, names);
  }
  return "";
}

int parse_command_line(CLI::App& app, const char* tool, int argc, char** argv) {
  try {
    app.parse(argc, argv);
    return -1;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // CLI11 blames the arguments after an unknown flag, or a required option the flag
    // hid ("--split is required"); the flag itself is the mistake to name.
    const std::string unknown = unknown_option_problem(app, argc, argv);
    std::fprintf(stderr, "%s: %s (see %s --help)\n", tool,
                 unknown.empty() ? e.what() : unknown.c_str(), tool);
    return kExitUsage;
  }
}

namespace {

// Filled before the handlers are installed; the handler only reads it (write(2) and
// _exit(2) are async-signal-safe, printf is not).
char interrupt_message[256];
std::atomic<void (*)()> interrupt_hook{nullptr};

void on_interrupt(int sig) {
  if (void (*hook)() = interrupt_hook.load()) hook();
  const ssize_t ignored = ::write(2, interrupt_message, std::strlen(interrupt_message));
  (void)ignored;
  ::_exit(128 + sig);
}

}  // namespace

void set_interrupt_hook(void (*hook)()) { interrupt_hook = hook; }

void exit_on_interrupt(const char* tool) {
  std::snprintf(interrupt_message, sizeof interrupt_message,
                "\n%s: interrupted; what is written is whole: run the same command with "
                "--resume to continue\n",
                tool);
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
}

int run_tool(const char* tool, const std::function<int()>& body) {
  // A reader that goes away (curio-run ... | head) must not kill a run that is writing its
  // results: a write to the closed pipe then fails with EPIPE instead, and the run ends
  // normally and says so.
  std::signal(SIGPIPE, SIG_IGN);
  try {
    const int code = body();
    if (std::ferror(stdout) || std::fflush(stdout) != 0)
      std::fprintf(stderr,
                   "%s: standard output could not be written (closed early?); the "
                   "files the run wrote are complete\n",
                   tool);
    return code;
  } catch (const CLI::Error& e) {
    std::fprintf(stderr, "%s: %s (see %s --help)\n", tool, e.what(), tool);
    return kExitUsage;
  } catch (const RunFailed& e) {
    std::fprintf(stderr, "%s: %s\n", tool, e.what());
    return kExitRunFailed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", tool, e.what());
    return 1;
  } catch (...) {
    std::fprintf(stderr, "%s: unknown error\n", tool);
    return 1;
  }
}

std::string unsigned_problem(const std::string& text) {
  const std::string expected = "expected an integer >= 0, got '" + text + "'";
  if (text.empty() || text.size() > 20) return expected;
  for (char c : text)
    if (c < '0' || c > '9') return expected;
  if (text.size() == 20 && text > "18446744073709551615") return expected + " (above 2^64 - 1)";
  return "";
}

std::string version_line(const char* tool) {
  return std::string(tool) + " " + CURIO_VERSION_STRING + " (plug-in ABI " +
         std::to_string(CURIO_PLUGIN_ABI_VERSION) + ")";
}

}  // namespace curio
