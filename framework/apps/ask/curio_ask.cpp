// SPDX-License-Identifier: MIT
// curio-ask: a person is the Oracle. The agent looks at each image of a dataset, asks the
// policy's questions in a local web page (or a terminal with --tty), learns from the
// replies, and trains its visual system after each image (docs/ask.md). This file is its
// command line; the parts are in apps/ask/ (ask_tool.hpp).
#include <signal.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include <curio/engine/config/tool.hpp>
#include <curio/engine/files/output_guard.hpp>
#include <curio/errors.hpp>
#include <curio/io/bounded_read.hpp>

#include "ask_tool.hpp"

namespace {

namespace fs = std::filesystem;
using namespace curio::ask_tool;

bool is_loopback(const std::string& host) {
  return host == "127.0.0.1" || host == "localhost" || host == "::1" || host == "[::1]";
}

/// SIGINT and SIGTERM stop the server between requests (in the terminal, or still loading,
/// they end the process at once: every save is atomic). They are taken by a thread with
/// sigwait (blocked everywhere else), because stopping the server is not async-signal-safe.
void handle_stop_signals() {
  // A browser that goes away mid-response must not end the process.
  std::signal(SIGPIPE, SIG_IGN);
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  std::thread([set] {
    int sig = 0;
    sigwait(&set, &sig);
    if (!stop_web_front()) {
      // Still loading: every save is atomic, nothing to finish. (A plain thread, not a
      // signal handler: unlink is safe here.)
      if (g_lock_ready) ::unlink(g_lock_file.c_str());
      std::_Exit(128 + sig);
    }
  }).detach();
}

/// After the command line: the checks that write nothing, the lock, the dialog, then the
/// terminal or the web front until the person stops.
int ask(CLI::App& app, Options& opt) {
  curio::setup_logging(opt.log_level);
  if (!opt.tty && !is_loopback(opt.host) && opt.token.empty())
    throw curio::Error("--host " + opt.host +
                       " lets other machines in: pass --token T as well "
                       "(every request must then carry it)");
  if (opt.port < 0 || opt.port > 65535) throw curio::Error("--port must be 0..65535");
  handle_stop_signals();
  // The real file, not the name it was given: the same session through a symlink is the
  // same session (one lock), and its atomic rewrites replace the file, not the link.
  opt.session = curio::resolved_path(opt.session).string();
  if (opt.schema.empty()) opt.schema = default_schema(opt);
  refuse_outputs_that_are_inputs(opt);
  // Before the lock file is made: a wrong --session writes nothing.
  require_if_present(opt.session, kMaxSessionBytes, "session", "a session file");
  // scenes.json may be large (every tool reads it whole): a regular file is all it must be.
  require_if_present((fs::path(opt.data) / "scenes.json").string(), curio::kMaxDataFileBytes,
                     "dataset file", "a scenes.json file");
  SessionLock lock(opt.session);
  Dialog dialog;
  start_dialog(app, opt, dialog);
  return opt.tty ? run_tty(dialog, opt) : run_web(dialog, opt);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "curio-ask: you are the Oracle. The agent looks at each image of a dataset, asks "
      "its policy's questions in a local web page (or the terminal with --tty), learns "
      "from your replies, and trains its visual system after each image. Every reply is "
      "saved at once; the same command resumes. docs/ask.md has the details.\n"
      "Example: curio-ask --data DIR --schema clevr --session s.json   (then open the "
      "printed address)",
      "curio-ask"};
  Options opt;
  app.add_option("--data", opt.data,
                 "curio dataset directory (scenes.json + images/); objects "
                 "need a bbox, attribute labels are optional")
      ->required();
  app.add_option("--schema", opt.schema,
                 "attribute schema name or .yaml file (e.g. clevr); default: the one --experiment "
                 "gives its dataset at --data, else the one --data's scenes.json names, else "
                 "that of the first dataset --experiment evaluates");
  app.add_option("--policy", opt.policy,
                 "question policy: a type (entropy, random, ...) or a .so path; with --experiment, "
                 "the label of one of its policies (e.g. Ours). Default: learned with the shipped "
                 "checkpoint (Ours)")
      ->capture_default_str();
  app.add_option(
      "--experiment", opt.experiment,
      "experiment file: --policy LABEL is its policy of that label, with its params; its "
      "vision, protocol.rounds, protocol.dialog_end and vision_training are used too");
  app.add_option("--param", opt.params,
                 "KEY=VALUE: set one param of the policy (repeatable), validated as in an "
                 "experiment file, e.g. --param skip_refused=true")
      ->allow_extra_args(false);
  app.add_option("--vision", opt.vision,
                 "visual system type or .so path (default: clevr_features when the dataset has "
                 "its images, else blind)");
  app.add_option("--rounds", opt.dialog.rounds, "at most this many questions per image")
      ->capture_default_str();
  app.add_option("--seed", opt.seed, "episode seed (the policy's and visual system's streams)")
      ->capture_default_str()
      ->check(CLI::Validator([](std::string& v) { return curio::unsigned_problem(v); }, "UINT"));
  app.add_option("--session", opt.session,
                 "session file: every reply is saved here, and an existing one is resumed")
      ->capture_default_str();
  app.add_option("--export-labels", opt.export_labels,
                 "keep this labels file (curio-data import-boxes format) up to date after every "
                 "reply; default: <session>.labels.json, written when the last image is done");
  app.add_option("--port", opt.port, "TCP port (0: any free one)")->capture_default_str();
  app.add_option("--host", opt.host,
                 "address to listen on; anything but 127.0.0.1/localhost/::1 "
                 "needs --token")
      ->capture_default_str();
  app.add_option("--token", opt.token,
                 "secret every request must carry (Authorization: Bearer T, or ?token=T)");
  app.add_flag("--tty", opt.tty, "ask in this terminal instead: numbered replies on stdin");
  app.add_option("--log-level", opt.log_level, "debug, info, warn or error")
      ->capture_default_str()
      ->check(CLI::IsMember({"debug", "info", "warn", "error"}));
  app.set_version_flag("--version", curio::version_line("curio-ask"));
  if (const int code = curio::parse_command_line(app, "curio-ask", argc, argv); code >= 0)
    return code;

  return curio::run_tool("curio-ask", [&] { return ask(app, opt); });
}
