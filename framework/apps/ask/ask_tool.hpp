// SPDX-License-Identifier: MIT
// apps/ask/ask_tool.hpp: the parts of curio-ask (docs/ask.md), private to the tool. Its
// command line is curio_ask.cpp; the plug-ins a person meets, ask_plugins.cpp; the dialog,
// its session file and lock, and what it may write, ask_dialog.cpp; the terminal,
// ask_terminal.cpp; the web page's server, ask_web_front.cpp. The dialog itself (a person as
// the Oracle, no I/O) is the engine's AskSession (curio/engine/ask/ask_session.hpp).
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <curio/engine/ask/ask_session.hpp>
#include <curio/engine/data/dataset.hpp>
#include <curio/engine/host/plugin_host.hpp>
#include <curio/engine/host/plugin_loader.hpp>

namespace curio::ask_tool {

using ojson = nlohmann::ordered_json;
/// A plug-in as a session file keeps it: its type or .so path, and the params given to it
/// as YAML scalar texts, paths made absolute so that a resume from another folder reads
/// the same files. Params left out take the plug-in's defaults.
struct PluginChoice {
  std::string name;
  std::map<std::string, std::string> params;
};

struct Options {
  std::string data, schema, policy = "learned", vision, host = "127.0.0.1", token;
  std::string session = "curio-ask-session.json", export_labels, experiment;
  std::vector<std::string> params;  ///< --param KEY=VALUE, in order
  int port = 8080;
  uint64_t seed = 0;
  bool tty = false;
  std::string log_level = "warn";

  // Resolved by choose_plugins (from --experiment, --policy, --vision, --param):
  PluginChoice policy_choice, vision_choice;
  std::string policy_label, rounds_from;  ///< for the page: the slot's label, the budget's source
  std::string experiment_dataset;         ///< the first dataset the experiment evaluates
  /// --rounds (20 by default), and with --experiment its dialog_end, threshold_floor,
  /// describe_asked_concept and vision_training (Experiment::dialog_settings).
  curio::DialogSettings dialog = curio::AskConfig{}.dialog;
};

/// The lock file of the running session, for the signal thread to remove when it ends the
/// process before the lock's destructor runs (still loading). Set once, read there only.
extern std::string g_lock_file;  // written once, before g_lock_ready is set
extern std::atomic<bool> g_lock_ready;

/// One process per session file: a second curio-ask on it would overwrite the first's
/// replies. flock() is released by the kernel when the process dies, even by kill -9; the
/// file itself is removed when curio-ask ends (Ctrl-C included), so none is left behind.
class SessionLock {
 public:
  /// Takes "<session>.lock", or throws curio::Error naming the curio-ask that holds it.
  explicit SessionLock(const std::string& session);
  ~SessionLock();
  SessionLock(const SessionLock&) = delete;
  SessionLock& operator=(const SessionLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

inline constexpr std::uintmax_t kMaxSessionBytes = std::uintmax_t(64) << 20;

/// Refuses a path that exists and is not a regular file of at most `max_bytes` (one that
/// does not exist passes: the caller knows whether that is fine).
void require_if_present(const std::string& path, std::uintmax_t max_bytes, const std::string& what,
                        const std::string& noun);

// ---- the plug-ins (ask_plugins.cpp) ------------------------------------------------------------

/// A plug-in named as on curio-run's command line (a registered type, or a .so path), its
/// params validated as an experiment's: an unknown key or a bad value is a one-line error.
curio::BoundPlugin bind_plugin(const curio::PluginRegistry& registry, curio::PluginKind kind,
                               const PluginChoice& choice, const std::string& option,
                               const std::string& cache_dir);
/// `learned` without a checkpoint refuses to run untrained; curio-ask means Ours, the
/// shipped checkpoint, unless random_init asks for an untrained policy.
void default_checkpoint(PluginChoice& policy);
/// --experiment FILE --policy LABEL: that policy slot of the experiment, with its params,
/// and the experiment's vision, rounds and protocol; without it, --policy and --vision name
/// plug-ins. Then every --param.
void choose_plugins(const CLI::App& app, const curio::PluginRegistry& registry, Options& opt);
/// --schema left out: the experiment's schema for --data, else --data's own, else the first
/// evaluated dataset's.
std::string default_schema(const Options& opt);

// ---- the dialog and its files (ask_dialog.cpp) -------------------------------------------------

/// The plug-ins and the session on them, made together from the seed: an undo replaces
/// all three.
struct LiveSession {
  curio::PluginPtr<curio::Policy> policy;
  curio::PluginPtr<curio::VisualSystem> vision;
  std::unique_ptr<curio::AskSession> session;  ///< last: destroyed before the plug-ins it uses
};

/// Everything a dialog needs, in destruction order: the live session refers to the bound
/// plug-ins, which refer to the dataset.
struct Dialog {
  curio::Dataset data;
  std::optional<curio::BoundPlugin> policy, vision;
  curio::AskConfig config;
  uint64_t seed = 0;
  std::string session_file, labels_file;
  bool export_always = false;
  std::unique_ptr<LiveSession> live;

  curio::AskSession& session() const { return *live->session; }

  /// After every change: the labels file when asked to keep it current, or once all is done.
  void export_labels() const;

  /// Fresh plug-ins from the seed and a session on them, the replies of `file` (when given)
  /// replayed; saving to the session file from then on.
  std::unique_ptr<LiveSession> make_live(const nlohmann::json* file,
                                         const std::string& source) const;

  /// Takes back the reply `last` (an answer or a label), which must be the last one: the
  /// session without it is replayed into fresh plug-ins, so memory, policy and visual system
  /// are exactly as before that reply; it is saved, and only then replaces the current one.
  void undo(curio::ReplyId last);
};

/// Where the labels go: --export-labels, else beside the session file.
std::string labels_path(const Options& opt);
/// An output never replaces an input: the labels file and the session file against every
/// file curio-ask reads, before anything is written.
void refuse_outputs_that_are_inputs(const Options& opt);
/// Loads the dataset and the plug-ins, adopts or checks an existing session file, and
/// starts (or resumes) the dialog into `d`; writes the session file at once.
void start_dialog(CLI::App& app, Options& opt, Dialog& d);
/// What the person has once every image is done: the files written, and the commands that
/// turn the labels into a dataset and evaluate on it.
ojson end_summary(const Dialog& d, const Options& opt);
/// The end, for a terminal: the files, the commands, and how to stop a server.
void print_end(const ojson& end, bool server);

// ---- the fronts --------------------------------------------------------------------------------

/// The dialog in this terminal: numbered replies on stdin (ask_terminal.cpp).
int run_tty(Dialog& d, const Options& opt);
/// The dialog in a local web page, served until stopped (ask_web_front.cpp).
int run_web(Dialog& d, const Options& opt);
/// Tells the running web front to stop after the request in progress; false when none runs.
bool stop_web_front();

}  // namespace curio::ask_tool
