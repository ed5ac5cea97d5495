// SPDX-License-Identifier: MIT
// curio-ask: a person is the Oracle. The agent looks at each image of a dataset, asks the
// policy's questions in a local web page (or a terminal with --tty), learns from the
// replies, and trains its visual system after each image (docs/ask.md).
#include <fcntl.h>
#include <signal.h>
#include <strings.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <curio/core/schema_io.hpp>
#include <curio/engine/ask/ask_session.hpp>
#include <curio/engine/config/config_fields.hpp>
#include <curio/engine/config/tool.hpp>
#include <curio/engine/data/dataset.hpp>
#include <curio/engine/host/plugin_host.hpp>
#include <curio/engine/host/plugin_loader.hpp>
#include <curio/engine/files/file_util.hpp>
#include <curio/errors.hpp>
#include <curio/io/bounded_read.hpp>
#include <curio/io/number_text.hpp>
#include <curio/vision/image_file.hpp>

#include "ask_page.hpp"

// Last: through <resolv.h> it defines the macro _res, a parameter name inside Eigen.
#include <httplib.h>

namespace {

namespace fs = std::filesystem;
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
  int port = 8080, rounds = 20;
  uint64_t seed = 0;
  bool tty = false;
  std::string log_level = "warn";

  // Resolved by choose_plugins (from --experiment, --policy, --vision, --param):
  PluginChoice policy_choice, vision_choice;
  std::string policy_label, rounds_from;  ///< for the page: the slot's label, the budget's source
  std::string experiment_dataset;  ///< the first dataset the experiment evaluates
  curio::DialogEnd dialog_end = curio::DialogEnd::all_known;
  double threshold_floor = 0.9;
  bool describe_asked_concept = false;
  curio::VisionTraining training;
};

bool is_loopback(const std::string& host) {
  return host == "127.0.0.1" || host == "localhost" || host == "::1" || host == "[::1]";
}

/// The lock file of the running session, for the signal thread to remove when it ends the
/// process before the lock's destructor runs (still loading). Set once, read there only.
std::string g_lock_file;              // written once, before g_lock_ready is set
std::atomic<bool> g_lock_ready{false};

/// One process per session file: a second curio-ask on it would overwrite the first's
/// replies. flock() is released by the kernel when the process dies, even by kill -9; the
/// file itself is removed when curio-ask ends (Ctrl-C included), so none is left behind.
class SessionLock {
 public:
  explicit SessionLock(const std::string& session) : path_(session + ".lock") {
    const fs::path parent = fs::path(path_).parent_path();
    if (!parent.empty()) fs::create_directories(parent);
    // A holder removes the file before it lets go: a starter that locked the file just
    // removed holds a lock nobody sees, so it checks that the name is still its file.
    for (int attempt = 0;; ++attempt) {
      fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
      if (fd_ < 0)
        throw curio::Error("cannot create '" + path_ + "': " + std::strerror(errno));
      if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
        ::close(fd_);
        throw curio::Error("session '" + session + "' is in use by another curio-ask (" + path_ +
                           " is locked); stop it first, or pass another --session");
      }
      struct stat held {}, named {};
      if (::fstat(fd_, &held) == 0 && ::stat(path_.c_str(), &named) == 0 &&
          held.st_dev == named.st_dev && held.st_ino == named.st_ino)
        break;
      ::close(fd_);
      if (attempt == 20) throw curio::Error("cannot lock '" + path_ + "': it keeps being replaced");
    }
    g_lock_file = path_;
    g_lock_ready = true;
  }
  ~SessionLock() {
    ::unlink(path_.c_str());  // while still holding it: see the constructor
    ::close(fd_);
  }
  SessionLock(const SessionLock&) = delete;
  SessionLock& operator=(const SessionLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

// ---- reading files ---------------------------------------------------------------------------

constexpr std::uintmax_t kMaxSessionBytes = std::uintmax_t(64) << 20;

/// Refuses a path that exists and is not a regular file of at most `max_bytes` (one that
/// does not exist passes: the caller knows whether that is fine).
void require_if_present(const std::string& path, std::uintmax_t max_bytes, const std::string& what,
                        const std::string& noun) {
  if (fs::exists(path)) curio::require_regular_file(path, max_bytes, what, noun);
}

bool names_a_file(const std::string& name) {
  return name.find('/') != std::string::npos || fs::path(name).extension() == ".so";
}

/// The slot of a chosen plug-in, as an experiment file would declare it.
curio::PluginSlot slot_of(const PluginChoice& choice, const std::string& option) {
  curio::PluginSlot slot;
  slot.label = choice.name;
  slot.file = option;
  if (names_a_file(choice.name))
    slot.path = fs::absolute(choice.name).string();
  else
    slot.type = choice.name;
  slot.params = YAML::Node(YAML::NodeType::Map);
  for (const auto& [key, text] : choice.params) slot.params[key] = text;
  return slot;
}

/// A plug-in named as on curio-run's command line (a registered type, or a .so path), its
/// params validated as an experiment's: an unknown key or a bad value is a one-line error.
curio::BoundPlugin bind_plugin(const curio::PluginRegistry& registry, curio::PluginKind kind,
                               const PluginChoice& choice, const std::string& option,
                               const std::string& cache_dir) {
  return curio::BoundPlugin(registry, kind, slot_of(choice, option), option,
                            fs::current_path().string(), cache_dir);
}

/// The params a plug-in declares, to know which values are paths.
std::vector<curio::ParamSpec> param_specs(const curio::PluginRegistry& registry, curio::PluginKind kind,
                                          const PluginChoice& choice, const std::string& option) {
  const curio::PluginSlot slot = slot_of(choice, option);
  curio::LoadedPlugin plugin;
  try {
    plugin = curio::resolve_plugin(registry, kind, slot.type, slot.path);
  } catch (const curio::PluginLoadError& e) {
    throw curio::PluginLoadError(e.path(), option + ": " + e.what());
  }
  return curio::call_plugin(plugin.name, "param_specs", [&] {
    return kind == curio::PluginKind::policy ? curio::instantiate<curio::Policy>(plugin)->param_specs()
                                             : curio::instantiate<curio::VisualSystem>(plugin)->param_specs();
  });
}

/// Sets one param; a relative path is taken from `base_dir` (the experiment file's folder
/// for its params, the current one for --param) by the experiment's own rule, made absolute
/// so that the session file resumes from any folder.
void set_param(PluginChoice& choice, const std::vector<curio::ParamSpec>& specs, const std::string& key,
               const std::string& text, const fs::path& base_dir) {
  std::string value = text;
  for (const curio::ParamSpec& spec : specs)
    if (spec.name == key && spec.type == curio::ParamType::path)
      value = curio::resolve_experiment_path(fs::absolute(base_dir).string(), text);
  choice.params[key] = value;  // an unknown key is refused when the plug-in is bound
}

/// An experiment's slot as a choice: its type or path, and its params.
PluginChoice choice_of(const curio::PluginSlot& slot, const std::vector<curio::ParamSpec>& specs,
                       const std::string& base_dir) {
  PluginChoice choice{slot.path.empty() ? slot.type : fs::absolute(slot.path).string(), {}};
  if (!slot.params.IsDefined() || slot.params.IsNull()) return choice;
  if (!slot.params.IsMap()) throw curio::Error(slot.where + ": params: expected a mapping");
  for (const auto& kv : slot.params) {
    const std::string key = kv.first.Scalar();
    if (!kv.second.IsScalar())
      throw curio::Error(slot.where + ": params." + key + ": expected a single value");
    set_param(choice, specs, key, kv.second.Scalar(), base_dir);
  }
  return choice;
}

/// The shipped Ours checkpoint: experiments/checkpoints/learned.ckpt. data_directory() is
/// the source tree's experiments/ (run from a build) or the installed share/curio, which
/// holds the experiments under experiments/.
std::string shipped_checkpoint() {
  const fs::path data = curio::data_directory();
  for (const fs::path& p : {data / "checkpoints" / "learned.ckpt",
                            data / "experiments" / "checkpoints" / "learned.ckpt"})
    if (fs::is_regular_file(p)) return fs::absolute(p).lexically_normal().string();
  return "";
}

/// `learned` without a checkpoint refuses to run untrained; curio-ask means Ours, the
/// shipped checkpoint, unless random_init asks for an untrained policy.
void default_checkpoint(PluginChoice& policy) {
  if (policy.name != "learned" || policy.params.count("checkpoint") || policy.params.count("random_init")) return;
  const std::string ckpt = shipped_checkpoint();
  if (ckpt.empty())
    throw curio::Error("--policy learned needs a checkpoint: pass --param checkpoint=FILE (the shipped "
                       "experiments/checkpoints/learned.ckpt is not under " + curio::data_directory() +
                       "), or --policy entropy");
  policy.params["checkpoint"] = ckpt;
  std::fprintf(stderr, "curio-ask: policy learned with the shipped checkpoint %s (--param checkpoint=FILE for another)\n",
               ckpt.c_str());
}

/// The dataset, readable without labels. Sizes missing from scenes.json come from the image
/// headers: the composer needs them for "left of" / "behind" and the page for the boxes.
curio::Dataset load(const Options& opt) {
  if (!fs::is_directory(opt.data)) throw curio::Error("--data: '" + opt.data + "' is not a directory");
  curio::Dataset d = curio::load_dataset(fs::absolute(opt.data).lexically_normal().string(),
                                         opt.schema, "ask", false, curio::LabelPolicy::optional);
  for (size_t i = 0; i < d.view.images.size(); ++i) {
    curio::ImageRef& ref = d.view.images[i];
    // The visual system reads every image whole (probe_image_file, which refused a pipe
    // already, reads only the header).
    require_if_present(ref.image_path, curio::kMaxImageBytes, "image", "an image file");
    if ((ref.width > 0 && ref.height > 0) || !fs::exists(ref.image_path)) continue;
    const curio::ImageFileSize size = curio::probe_image_file(ref.image_path);
    ref.width = d.scenes[i].width = size.width;
    ref.height = d.scenes[i].height = size.height;
  }
  return d;
}

bool all_images_exist(const curio::Dataset& d) {
  for (const auto& im : d.view.images)
    if (!fs::exists(im.image_path)) return false;
  return true;
}

/// --experiment FILE --policy LABEL: that policy slot of the experiment, with its params,
/// and the experiment's vision (unless --vision), rounds (unless --rounds), dialog end,
/// threshold floor and visual-system training, so the person meets the agent curio-run
/// evaluates. Without it, --policy and --vision name plug-ins. Then every --param.
void choose_plugins(const CLI::App& app, const curio::PluginRegistry& registry, Options& opt) {
  opt.policy_choice = {opt.policy, {}};
  opt.vision_choice = {opt.vision, {}};
  opt.rounds_from = app.count("--rounds")    ? "--rounds"
                    : opt.experiment.empty() ? "the default of --rounds"
                                             : "protocol.rounds of " + opt.experiment;
  if (!opt.experiment.empty()) {
    const curio::Experiment exp = curio::load_experiment(opt.experiment, {});
    std::string labels;
    for (const auto& p : exp.policies) labels += (labels.empty() ? "'" : ", '") + p.label + "'";
    if (!app.count("--policy"))
      throw curio::Error("--experiment needs --policy LABEL, one of the experiment's policies: " + labels);
    const auto slot = std::find_if(exp.policies.begin(), exp.policies.end(),
                                   [&](const curio::PluginSlot& p) { return p.label == opt.policy; });
    if (slot == exp.policies.end())
      throw curio::Error(opt.experiment + ": no policy labelled '" + opt.policy + "'; its labels: " + labels);
    auto name_of = [](const curio::PluginSlot& p) { return p.path.empty() ? p.type : p.path; };
    opt.policy_choice = choice_of(
        *slot, param_specs(registry, curio::PluginKind::policy, {name_of(*slot), {}}, slot->where), exp.base_dir);
    if (!app.count("--vision") && !name_of(exp.vision).empty())
      opt.vision_choice = choice_of(
          exp.vision, param_specs(registry, curio::PluginKind::visual_system, {name_of(exp.vision), {}}, exp.vision.where),
          exp.base_dir);
    if (!exp.evaluate.empty()) opt.experiment_dataset = exp.evaluate.front();
    if (!app.count("--rounds")) opt.rounds = exp.protocol.rounds;
    opt.policy_label = opt.policy;
    opt.dialog_end = exp.protocol.dialog_end;
    opt.threshold_floor = exp.protocol.threshold_floor;
    opt.describe_asked_concept = exp.protocol.describe_asked_concept;
    opt.training = exp.training;
  }
  if (opt.params.empty()) return;
  const auto specs = param_specs(registry, curio::PluginKind::policy, opt.policy_choice, "--policy");
  for (const std::string& kv : opt.params) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw curio::Error("--param " + curio::quoted_excerpt(kv) + ": expected KEY=VALUE (e.g. skip_refused=true)");
    set_param(opt.policy_choice, specs, kv.substr(0, eq), kv.substr(eq + 1), fs::current_path());
  }
}

/// --schema left out: the schema the experiment gives its dataset at --data, else the one
/// --data's scenes.json names, else the first evaluated dataset's (its schema, or the split
/// it generates), so `--experiment F --policy L --data D` is the agent curio-run runs on D.
std::string default_schema(const Options& opt) {
  std::optional<curio::Experiment> exp;
  if (!opt.experiment.empty()) exp = curio::load_experiment(opt.experiment, {});
  std::error_code ec;
  const fs::path data = fs::weakly_canonical(fs::absolute(opt.data), ec);
  if (exp)
    for (const curio::DatasetSpec& d : exp->datasets) {
      if (d.path.empty() || d.schema.empty()) continue;  // generated in the cache: not --data
      const fs::path p = fs::weakly_canonical(fs::absolute(d.path), ec);
      if (!ec && p == data) return d.schema;
    }
  const std::string own = curio::scenes_file_schema(opt.data);
  if (!own.empty()) return own;
  if (exp && !exp->evaluate.empty())
    for (const curio::DatasetSpec& d : exp->datasets)
      if (d.name == exp->evaluate.front()) {
        if (!d.schema.empty()) return d.schema;
        if (d.has_generate) return d.generate.split;
      }
  throw curio::Error("--data " + opt.data + ": its scenes.json names no schema" +
                     (exp ? " and " + opt.experiment + " gives none for it" : std::string()) +
                     "; pass --schema NAME or FILE.yaml (e.g. --schema clevr)");
}

std::optional<curio::DialogEnd> dialog_end_named(const std::string& name) {
  for (const auto end : {curio::DialogEnd::budget, curio::DialogEnd::all_known, curio::DialogEnd::all_confirmed})
    if (name == curio::dialog_end_name(end)) return end;
  return std::nullopt;
}

/// The options a session file fixes. Given on the command line (or by --experiment) they
/// must agree with it; left out, they are taken from it, so `curio-ask --data D --schema S
/// --session F` resumes. Files from before params and dialog_end were kept read as none
/// and all_known, which is what they ran with.
void adopt_session_config(const nlohmann::json& file, const std::string& path,
                          const curio::Dataset& data, const CLI::App& app, Options& opt) {
  auto fail = [&](const std::string& what) {
    throw curio::Error("session '" + path + "' " + what +
                       "; pass the same options (or leave them out), or another --session");
  };
  if (!file.is_object() || file.value("format", "") != "curio-ask-session")
    throw curio::Error(path + ": not a curio-ask session file (no \"format\": \"curio-ask-session\")");
  if (file.value("version", 0) != 1)
    throw curio::Error(path + ": session file version " + std::to_string(file.value("version", 0)) +
                       " is not one this curio-ask reads (1)");
  const auto& ds = file.value("dataset", nlohmann::json::object());
  if (ds.value("scenes_hash", "") != data.content_hash)
    fail("belongs to another dataset (" + ds.value("directory", std::string("?")) +
         ", scenes.json hash " + ds.value("scenes_hash", std::string("?")) + "), not --data " +
         opt.data + " (hash " + data.content_hash + ")");
  if (ds.value("schema", "") != data.schema->name)
    fail("was made with --schema " + ds.value("schema", std::string("?")));
  const auto& c = file.value("config", nlohmann::json::object());
  const bool from_experiment = !opt.experiment.empty();
  auto adopt_text = [&](bool given, const char* option, const char* key, std::string& value) {
    const std::string saved = c.value(key, std::string());
    if (given && value != saved) fail("was made with " + std::string(option) + " " + saved);
    value = saved;
  };
  auto adopt_number = [&](bool given, const char* option, const char* key, auto& value) {
    using T = std::decay_t<decltype(value)>;
    if (!c.contains(key) || !c[key].is_number_integer()) fail("has no integer config." + std::string(key));
    const T saved = c[key].get<T>();
    if (given && value != saved)
      fail("was made with " + std::string(option) + " " + std::to_string(saved));
    value = saved;
  };
  auto adopt_params = [&](bool given, const char* key, std::map<std::string, std::string>& value) {
    std::map<std::string, std::string> saved;
    const nlohmann::json texts = c.value(key, nlohmann::json::object());
    for (const auto& [k, v] : texts.items()) {
      if (!v.is_string()) fail("has a config." + std::string(key) + "." + k + " that is not a string");
      saved[k] = v.get<std::string>();
    }
    if (given && value != saved)
      fail("was made with " + std::string(key) + " " + nlohmann::json(saved).dump() + ", not " +
           nlohmann::json(value).dump());
    value = saved;
  };
  adopt_text(app.count("--policy") > 0, "--policy", "policy", opt.policy_choice.name);
  adopt_params(from_experiment || app.count("--param") > 0, "params", opt.policy_choice.params);
  const bool vision_given = app.count("--vision") > 0 || !opt.vision_choice.name.empty();
  adopt_text(vision_given, "--vision", "vision", opt.vision_choice.name);
  adopt_params(vision_given, "vision_params", opt.vision_choice.params);
  adopt_number(app.count("--rounds") > 0 || from_experiment, "--rounds", "rounds", opt.rounds);
  adopt_number(app.count("--seed") > 0, "--seed", "seed", opt.seed);
  // The protocol an experiment brings; a session without one ran with the defaults.
  const std::string end = c.value("dialog_end", std::string("all_known"));
  const std::optional<curio::DialogEnd> saved_end = dialog_end_named(end);
  if (!saved_end) fail("has an unknown config.dialog_end " + curio::quoted_excerpt(end));
  if (from_experiment && *saved_end != opt.dialog_end) fail("was made with protocol.dialog_end " + end);
  opt.dialog_end = *saved_end;
  const double floor = c.value("threshold_floor", 0.9);
  if (from_experiment && floor != opt.threshold_floor)
    fail("was made with protocol.threshold_floor " + curio::format_general(floor));
  opt.threshold_floor = floor;
  const bool asked = c.value("describe_asked_concept", false);
  if (from_experiment && asked != opt.describe_asked_concept)
    fail(std::string("was made with protocol.describe_asked_concept ") + (asked ? "true" : "false"));
  opt.describe_asked_concept = asked;
  const auto& t = c.value("training", nlohmann::json::object());
  curio::VisionTraining saved;
  saved.enabled = t.value("enabled", saved.enabled);
  saved.steps = t.value("steps", saved.steps);
  saved.learning_rate = t.value("learning_rate", saved.learning_rate);
  saved.lr_decay = t.value("lr_decay", saved.lr_decay);
  saved.min_labels_per_state = t.value("min_labels_per_state", saved.min_labels_per_state);
  const curio::VisionTraining& w = opt.training;
  if (from_experiment && (w.enabled != saved.enabled || w.steps != saved.steps || w.learning_rate != saved.learning_rate ||
                          w.lr_decay != saved.lr_decay || w.min_labels_per_state != saved.min_labels_per_state))
    fail("was made with another visual-system training (config.training)");
  opt.training = saved;
}

/// Where the labels go: --export-labels, else beside the session file.
std::string labels_path(const Options& opt) {
  if (!opt.export_labels.empty()) return opt.export_labels;
  fs::path p(opt.session);
  return (p.parent_path() / (p.stem().string() + ".labels.json")).string();
}

// ---- outputs are not inputs ------------------------------------------------------------------

/// The path with symlinks and "." / ".." resolved as far as it exists.
fs::path resolved(const fs::path& p) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(p, ec);
  if (ec) return p.lexically_normal();
  const fs::path r = fs::weakly_canonical(absolute, ec);
  return ec ? absolute.lexically_normal() : r;
}

/// A path as a file: its device and inode when it exists (after symlinks), so that a hard
/// link, a symlink and another spelling of one file are one file, and its resolved path,
/// which also matches a file not made yet, or "new/../file" (file, once new/ is made).
struct FileKey {
  std::optional<std::pair<dev_t, ino_t>> inode;
  fs::path path;
  explicit FileKey(const fs::path& p) : path(resolved(p)) {
    struct stat st;
    if (::stat(p.c_str(), &st) == 0) inode = std::make_pair(st.st_dev, st.st_ino);
  }
  bool operator==(const FileKey& o) const { return (inode && inode == o.inode) || path == o.path; }
};

struct NamedPath {
  std::string what;  ///< "--export-labels", "the session file", ...
  fs::path path;
};

/// The files curio-ask reads and must never write: the schema file, and every file under
/// --data. The dataset's own files (scenes.json, .curio-owner, everything in images/)
/// always count; any other is left out when it is curio-ask's own session, lock or labels
/// file, which may be kept beside the dataset and resumed.
std::vector<NamedPath> dataset_inputs(const Options& opt, const std::vector<FileKey>& own) {
  std::vector<NamedPath> in;
  // As load_schema finds it: a .yaml/.yml path, else a schema of the data directory.
  const fs::path schema(opt.schema);
  const bool is_path = schema.extension() == ".yaml" || schema.extension() == ".yml";
  in.push_back({"the schema file",
                is_path ? schema : fs::path(curio::data_directory()) / "schemas" / (opt.schema + ".yaml")});
  std::error_code ec;
  if (!fs::is_directory(opt.data, ec)) return in;  // load() says what is wrong with --data
  for (fs::recursive_directory_iterator it(opt.data, fs::directory_options::skip_permission_denied, ec), end;
       !ec && it != end; it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    const fs::path relative = it->path().lexically_relative(opt.data);
    const bool dataset_file =
        relative == "scenes.json" || relative == ".curio-owner" || *relative.begin() == "images";
    if (!dataset_file && std::find(own.begin(), own.end(), FileKey(it->path())) != own.end()) continue;
    in.push_back({"a file of the dataset", it->path()});
  }
  return in;
}

/// An output never replaces an input: the labels file (--export-labels, or the one beside
/// the session) and the session file are checked against every file curio-ask reads,
/// before anything is written. `--export-labels S`, S the session file, replaced its
/// replies; with the dataset's scenes.json it destroyed the dataset.
void refuse_outputs_that_are_inputs(const Options& opt) {
  const NamedPath session{"the session file", opt.session};
  const NamedPath labels{opt.export_labels.empty() ? "the labels file beside --session" : "--export-labels",
                         labels_path(opt)};
  auto refuse = [](const NamedPath& out, const NamedPath& in) {
    throw curio::Error(out.what + " '" + out.path.string() + "' is " + in.what + " '" + in.path.string() +
                       "'; curio-ask never writes over a file it reads: choose another path");
  };
  const FileKey labels_key(labels.path), session_key(session.path);
  if (labels_key == session_key) refuse(labels, session);
  const std::vector<NamedPath> inputs =
      dataset_inputs(opt, {session_key, FileKey(opt.session + ".lock"), labels_key});
  for (const NamedPath& in : inputs) {
    const FileKey key(in.path);
    if (labels_key == key) refuse(labels, in);
    if (session_key == key) refuse({"--session", session.path}, in);
  }
}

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
  void export_labels() const {
    if (export_always || session().done())
      curio::write_file_atomic(labels_file, session().labels_json().dump(1) + "\n");
  }

  /// Fresh plug-ins from the seed and a session on them, the replies of `file` (when given)
  /// replayed; saving to the session file from then on.
  std::unique_ptr<LiveSession> make_live(const nlohmann::json* file, const std::string& source) const {
    auto a = std::make_unique<LiveSession>();
    a->policy = policy->make_policy(seed);
    a->vision = vision->make_vision(seed, *data.schema);
    curio::call_plugin(vision->name(), "prepare", [&] { a->vision->prepare(data.view); });
    a->session = std::make_unique<curio::AskSession>(data, *a->policy, policy->name(), *a->vision,
                                                     vision->name(), config);
    if (file) a->session->replay(*file, source);
    const std::string path = session_file;
    a->session->set_saver([path](const ojson& j) { curio::write_file_atomic(path, j.dump(1) + "\n"); });
    return a;
  }

  /// Takes back the reply `last` (an answer or a label), which must be the last one: the
  /// session without it is replayed into fresh plug-ins, so memory, policy and visual system
  /// are exactly as before that reply; it is saved, and only then replaces the current one.
  void undo(curio::ReplyId last) {
    const nlohmann::json before = nlohmann::json::parse(session().session_before_last(last).dump());
    std::unique_ptr<LiveSession> fresh = make_live(&before, session_file + " (undo)");
    curio::write_file_atomic(session_file, fresh->session->session_json().dump(1) + "\n");
    live = std::move(fresh);
  }
};

void start_dialog(CLI::App& app, Options& opt, Dialog& d) {
  d.data = load(opt);
  const curio::PluginRegistry registry(curio::PluginRegistry::default_directories());
  choose_plugins(app, registry, opt);
  nlohmann::json saved;
  const bool resume = fs::exists(opt.session);
  if (resume) {
    try {
      saved = nlohmann::json::parse(curio::read_regular_file(opt.session, kMaxSessionBytes, "session", "a session file"));
    } catch (const nlohmann::json::exception& e) {
      throw curio::Error(opt.session + ": not valid JSON (" + e.what() + ")");
    }
    adopt_session_config(saved, opt.session, d.data, app, opt);
    // A budget other than the default came from the session's first start; the default
    // still reads as the default, so a restart shows the page it showed before.
    if (!app.count("--rounds") && opt.experiment.empty() && opt.rounds != Options{}.rounds)
      opt.rounds_from = "the session file";
  }
  if (opt.vision_choice.name.empty())
    opt.vision_choice.name = all_images_exist(d.data) ? "clevr_features" : "blind";
  default_checkpoint(opt.policy_choice);
  if (opt.rounds < 1) throw curio::Error("--rounds must be at least 1");

  const std::string cache = (fs::path(curio::cache_directory()) / "features").string();
  d.policy.emplace(bind_plugin(registry, curio::PluginKind::policy, opt.policy_choice, "--policy", cache));
  d.vision.emplace(bind_plugin(registry, curio::PluginKind::visual_system, opt.vision_choice, "--vision", cache));
  d.seed = opt.seed;
  d.session_file = opt.session;
  curio::AskConfig& config = d.config;
  config.policy = opt.policy_choice.name;
  config.params = opt.policy_choice.params;
  config.vision = opt.vision_choice.name;
  config.vision_params = opt.vision_choice.params;
  config.rounds = opt.rounds;
  config.seed = opt.seed;
  config.dialog_end = opt.dialog_end;
  config.threshold_floor = opt.threshold_floor;
  config.describe_asked_concept = opt.describe_asked_concept;
  config.training = opt.training;
  config.label = opt.policy_label;
  config.rounds_from = opt.rounds_from;
  d.live = d.make_live(resume ? &saved : nullptr, opt.session);
  // Written now, not at the first reply: an unwritable place fails before any work.
  curio::write_file_atomic(d.session_file, d.session().session_json().dump(1) + "\n");
  d.labels_file = labels_path(opt);
  d.export_always = !opt.export_labels.empty();
  d.export_labels();
  // The experiment's label first, as the page names it: "policy 'curio net' (learned)".
  const std::string policy_text = opt.policy_label.empty()
                                      ? d.policy->name()
                                      : "'" + opt.policy_label + "' (" + d.policy->name() + ")";
  std::fprintf(stderr, "curio-ask: %d images (schema %s), policy %s, vision %s; session %s%s\n",
               d.data.size(), d.data.schema->name.c_str(), policy_text.c_str(),
               d.vision->name().c_str(), opt.session.c_str(),
               resume ? (" resumed at image " + std::to_string(d.session().position() + 1) +
                         ", round " + std::to_string(d.session().round()))
                            .c_str()
                      : "");
}

// ---- the end ---------------------------------------------------------------------------------

/// `text` as one shell word: as it is when nothing in it is special, else single-quoted.
std::string shell_word(const std::string& text) {
  const bool plain = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || std::strchr("_-./=:+,@%", c);
  });
  if (plain) return text;
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// What the person has once every image is done: the files written, and the commands that
/// turn the labels into a dataset and evaluate on it (docs/datasets.md).
ojson end_summary(const Dialog& d, const Options& opt) {
  const fs::path session(opt.session);
  const std::string out = (session.parent_path() / (session.stem().string() + "-dataset")).string();
  const std::string experiment = opt.experiment.empty() ? "EXPERIMENT.yaml" : opt.experiment;
  const std::string dataset = opt.experiment_dataset.empty() ? "NAME" : opt.experiment_dataset;
  return {{"files", {opt.session, d.labels_file}},
          {"commands",
           {"curio-data import-boxes --labels " + shell_word(d.labels_file) + " --images " +
                shell_word((fs::path(opt.data) / "images").string()) + " --schema " +
                shell_word(opt.schema) + " --out " + shell_word(out),
            "curio-run " + shell_word(experiment) + " --set datasets." + dataset + ".path=" +
                shell_word(fs::absolute(out).string())}},
          {"stop", "curio-ask keeps serving (Undo, the labels) until you stop it: Ctrl-C in its terminal"}};
}

/// The end, for a terminal: the files, the commands, and how to stop a server.
void print_end(const ojson& end, bool server) {
  std::fprintf(stderr, "curio-ask: every image is done. Written: %s and %s\n",
               end["files"][0].get<std::string>().c_str(), end["files"][1].get<std::string>().c_str());
  std::fprintf(stderr, "curio-ask: the labels as a dataset, then an experiment on it:\n  %s\n  %s\n",
               end["commands"][0].get<std::string>().c_str(), end["commands"][1].get<std::string>().c_str());
  if (server) std::fprintf(stderr, "curio-ask: %s\n", end["stop"].get<std::string>().c_str());
}

// ---- terminal --------------------------------------------------------------------------------

std::string words(std::string s) {
  for (char& c : s) c = c == '_' ? ' ' : c;
  return s;
}

std::string reply_words(const std::string& choice) {
  if (choice == curio::kAmbiguousReply) return "I can't tell which one";
  if (choice == curio::kInvalidReply) return "There is no such object";
  return words(choice);
}

void print_beliefs(const ojson& state) {
  for (const auto& o : state["beliefs"]) {
    std::printf("  object %d:", o["object"].get<int>());
    for (const auto& c : o["concepts"]) {
      const std::string src = c["source"];
      if (src == "unknown")
        std::printf("  %s ?(%s %.2f)", c["concept"].get<std::string>().c_str(),
                    words(c["guess"].get<std::string>()).c_str(), c["p"].get<double>());
      else
        std::printf("  %s=%s%s", c["concept"].get<std::string>().c_str(),
                    words(c["state"].get<std::string>()).c_str(), src == "answer" ? "*" : "~");
    }
    std::printf("\n");
  }
  std::printf("  (* your answer, ~ visual system, ? unknown: the visual guess)\n");
}

/// "l OBJECT CONCEPT STATE" ("l 2 color red"): the person's own label; a bare "l" says how.
void label_from_tty(Dialog& d, const std::string& line) {
  std::istringstream words(line.substr(1));
  std::string object_text, concept_name, state, extra;
  if (!(words >> object_text >> concept_name >> state) || (words >> extra)) {
    std::printf("  to label an object, type: l OBJECT CONCEPT STATE (e.g. l 0 %s %s); b shows the objects\n",
                d.data.schema->concepts[0].name.c_str(), d.data.schema->concepts[0].states[0].c_str());
    return;
  }
  char* end = nullptr;
  const long object = std::strtol(object_text.c_str(), &end, 10);
  if (object_text.empty() || *end != '\0' || object < 0 || object > std::numeric_limits<int>::max())
    throw curio::AskRequestError(curio::AskRequestError::bad_reply,
                                 curio::quoted_excerpt(object_text) + " is not an object number (b shows them)");
  d.session().label(d.session().position(), static_cast<int>(object), concept_name, state);
  std::printf("  -> labelled: the %s of object %ld is %s\n", concept_name.c_str(), object,
              reply_words(state).c_str());
}

int run_tty(Dialog& d, const Options& opt) {
  int shown_image = -1;
  std::string line;
  while (!d.session().done()) {
    const ojson state = d.session().state_json();
    if (shown_image != d.session().position()) {
      shown_image = d.session().position();
      // The path, so the person can open the image beside the terminal.
      std::printf("\nimage %d of %d: %s (%zu objects)\n  file: %s\n", d.session().position() + 1,
                  d.session().num_images(), state["image"].get<std::string>().c_str(), state["beliefs"].size(),
                  d.data.view.images[d.session().position()].image_path.c_str());
    }
    const std::vector<std::string> choices = d.session().choices();
    if (const curio::Question* q = d.session().question()) {
      std::printf("Q%d: %s\n", d.session().round() + 1, q->text.c_str());
      for (size_t i = 0; i < choices.size(); ++i)
        std::printf("  %zu) %s\n", i + 1, reply_words(choices[i]).c_str());
      std::printf("  n) next image   u) undo   b) beliefs   l) label an object   q) quit\n");
      std::printf("  (type 1-%zu or a reply's name, or n, u, b, l, q; then Enter)\n> ", choices.size());
    } else {
      std::printf("The dialog on this image is over.  n) next image   u) undo   b) beliefs   l) label   q) quit\n");
      std::printf("  (type n, u, b, l or q; then Enter)\n> ");
    }
    std::fflush(stdout);
    if (!std::getline(std::cin, line)) break;  // end of input: everything is saved already
    line.erase(0, line.find_first_not_of(" \t\r"));
    line.erase(line.find_last_not_of(" \t\r") + 1);
    if (line == "q") break;
    if (line == "b") {
      print_beliefs(state);
      continue;
    }
    try {
      if (line == "n") {
        d.session().next_image();
      } else if (line == "u") {
        d.undo(d.session().last_reply());
        std::printf("  the last reply is taken back\n");
      } else if (line == "l" || line.rfind("l ", 0) == 0) {
        label_from_tty(d, line);
      } else {
        std::string reply = line;
        char* end = nullptr;
        const long n = std::strtol(line.c_str(), &end, 10);
        if (!line.empty() && end && *end == '\0' && n >= 1 && n <= static_cast<long>(choices.size()))
          reply = choices[static_cast<size_t>(n - 1)];
        d.session().answer(reply);
        const ojson after = d.session().state_json();
        const ojson& last = after["last"];
        std::printf("  -> %s: the %s of object %d%s\n", reply_words(reply).c_str(),
                    last["concept"].get<std::string>().c_str(), last["target"].get<int>(),
                    last["reference"].is_null()
                        ? ""
                        : (", relative to object " + std::to_string(last["reference"].get<int>())).c_str());
      }
      d.export_labels();
    } catch (const curio::AskRequestError& e) {
      std::printf("  %s\n", e.what());
    }
  }
  if (d.session().done()) {
    std::printf("\nAll %d images are done; labels in %s\n", d.session().num_images(), d.labels_file.c_str());
    print_end(end_summary(d, opt), false);
  }
  std::printf("session saved in the session file; run the same command to go on\n");
  return 0;
}

// ---- web -------------------------------------------------------------------------------------

void reply_json(httplib::Response& res, int status, const ojson& body) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(body.dump(), "application/json");
}

void reply_error(httplib::Response& res, int status, const std::string& message) {
  reply_json(res, status, {{"error", message}});
}

const char* mime_type(const std::string& file) {
  std::string ext = fs::path(file).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".gif") return "image/gif";
  if (ext == ".bmp") return "image/bmp";
  if (ext == ".webp") return "image/webp";
  return "application/octet-stream";
}

/// Equal strings, in time that does not depend on where they differ.
bool same_secret(const std::string& given, const std::string& expected) {
  if (expected.empty() || given.size() != expected.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < given.size(); ++i)
    diff |= static_cast<unsigned char>(given[i] ^ expected[i]);
  return diff == 0;
}

/// A Host header that names this machine: localhost, 127.0.0.1 or [::1], then at most an
/// optional ":PORT" of 1 to 5 digits. Nothing looser: "127.0.0.1:1@evil.com" or
/// "localhost:evil" begin like a local name but are not one.
bool names_this_machine(const std::string& host) {
  for (const std::string name : {"localhost", "127.0.0.1", "[::1]"}) {
    if (host.size() < name.size() || strncasecmp(host.c_str(), name.c_str(), name.size()) != 0) continue;
    const std::string port = host.substr(name.size());
    if (port.empty()) return true;
    return port[0] == ':' && port.size() >= 2 && port.size() <= 6 &&
           std::all_of(port.begin() + 1, port.end(), [](char c) { return c >= '0' && c <= '9'; });
  }
  return false;
}

constexpr size_t kMaxBody = 64 * 1024;  ///< the largest request body read

/// Answers a request whose body is not to be read, from its headers alone (true). A body
/// must say how long it is: httplib (0.11) bounds only a Content-Length body by
/// set_payload_max_length (and reads an oversized one to the end to discard it), but reads
/// a chunked one, or inflates a compressed one, whole. A body refused here is never read,
/// and with one request per connection never taken for a next request either.
bool refuse_body(const httplib::Request& req, httplib::Response& res) {
  if (req.has_header("Transfer-Encoding")) {
    reply_error(res, 411, "send the body with a Content-Length (no Transfer-Encoding)");
  } else if (req.has_header("Content-Encoding")) {
    reply_error(res, 415, "a compressed body (Content-Encoding) is not accepted");
  } else if (req.get_header_value_count("Content-Length") > 1) {
    reply_error(res, 400, "more than one Content-Length header");
  } else if (std::strtoull(req.get_header_value("Content-Length").c_str(), nullptr, 10) > kMaxBody) {
    reply_error(res, 413, "the body is larger than " + std::to_string(kMaxBody / 1024) + " KiB");
  } else {
    return false;
  }
  return true;
}

/// `text` as one URL query value: every byte but A-Z a-z 0-9 - . _ ~ as %XX, so a token
/// with '&', ' ' or '#' in it survives the printed address (httplib decodes it back).
std::string percent_encoded(const std::string& text) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~') {
      out += ch;
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

/// A whole number >= 0 that fits an int under `key`, as the ids of /api/state are.
std::optional<int> id_field(const nlohmann::json& body, const char* key) {
  if (!body.contains(key) || !body[key].is_number_unsigned()) return std::nullopt;
  const uint64_t v = body[key].get<uint64_t>();
  if (v > static_cast<uint64_t>(std::numeric_limits<int>::max())) return std::nullopt;
  return static_cast<int>(v);
}

std::atomic<httplib::Server*> g_server{nullptr};

/// The web front end of one dialog (docs/ask.md): the page, the API over the session, and
/// the dataset's images, one request at a time changing or reading the session.
class WebFront {
 public:
  WebFront(Dialog& d, const Options& opt) : d_(d), opt_(opt), done_shown_(d.session().done()) {
    for (size_t i = 0; i < d.data.scenes.size(); ++i)
      images_[d.data.scenes[i].image_filename] = d.data.view.images[i].image_path;
    set_limits();
    server_.set_pre_routing_handler(
        [this](const httplib::Request& req, httplib::Response& res) { return guard(req, res); });
    route_reads();
    route_changes();
    route_errors();
  }

  /// Binds, prints the address, and serves until stopped (SIGINT, SIGTERM).
  int run() {
    int port = opt_.port;
    if (port == 0) {
      port = server_.bind_to_any_port(opt_.host);
      if (port < 0) throw curio::Error("cannot listen on " + opt_.host + " (any port)");
    } else if (!server_.bind_to_port(opt_.host, port)) {
      throw curio::Error("cannot listen on " + opt_.host + ":" + std::to_string(port) +
                         " (in use? pass another --port, or --port 0 for a free one)");
    }
    const std::string shown_host = opt_.host.find(':') != std::string::npos && opt_.host[0] != '['
                                       ? "[" + opt_.host + "]" : opt_.host;
    std::printf("curio-ask: open http://%s:%d/%s\n", shown_host.c_str(), port,
                opt_.token.empty() ? "" : ("?token=" + percent_encoded(opt_.token)).c_str());
    std::fflush(stdout);
    g_server = &server_;
    server_.listen_after_bind();
    g_server = nullptr;
    std::fprintf(stderr, "curio-ask: stopped; every reply is in %s\n", opt_.session.c_str());
    return 0;
  }

 private:
  using Handled = httplib::Server::HandlerResponse;

  void set_limits() {
    server_.set_payload_max_length(kMaxBody);
    // One request per connection: httplib keeps a connection open after a response even when
    // the request's body was refused unread, and would then parse that body as requests. The
    // page loses a millisecond a request by reconnecting.
    server_.set_keep_alive_max_count(1);
    // A connection that sends nothing, or half a request, holds a worker until a timeout: the
    // defaults (5 s each, 8 workers) let twenty idle connections stall the page for 20 s. A
    // request comes whole within milliseconds from a browser, and the pool is larger than
    // the connections a browser opens, so a stray or hostile few cannot take every worker.
    server_.set_keep_alive_timeout(1);  // for the first request of a connection too
    server_.set_read_timeout(2, 0);
    server_.set_write_timeout(5, 0);
    server_.new_task_queue = [] { return new httplib::ThreadPool(64); };
  }

  /// Before any route: the body rules, then the token, or without one this machine only.
  Handled guard(const httplib::Request& req, httplib::Response& res) const {
    if (refuse_body(req, res)) return Handled::Handled;
    if (!opt_.token.empty()) {
      const std::string auth = req.get_header_value("Authorization");
      const bool ok = same_secret(auth, "Bearer " + opt_.token) ||
                      same_secret(req.get_param_value("token"), opt_.token);
      if (!ok) {
        res.set_header("WWW-Authenticate", "Bearer");
        reply_error(res, 401, "missing or wrong token (send Authorization: Bearer T or ?token=T)");
        return Handled::Handled;
      }
    } else if (req.get_header_value_count("Host") != 1 ||
               !names_this_machine(req.get_header_value("Host"))) {
      // Without a token only this machine may talk to us, and a web page must not reach us
      // through a DNS name that resolves to 127.0.0.1 (DNS rebinding). One Host header only:
      // with two, a proxy and httplib could each read another.
      reply_error(res, 403, req.get_header_value_count("Host") > 1
                                ? "more than one Host header"
                                : "the Host header must name this machine: localhost, 127.0.0.1 "
                                  "or [::1], with an optional :PORT");
      return Handled::Handled;
    }
    return Handled::Unhandled;
  }

  ojson state() const {
    ojson j = d_.session().state_json();
    j["labels_file"] = (d_.export_always || d_.session().done()) ? ojson(d_.labels_file) : ojson(nullptr);
    j["end"] = d_.session().done() ? end_summary(d_, opt_) : ojson(nullptr);
    return j;
  }

  /// A change: checked, saved, applied, labels exported. 4xx when the request is wrong for
  /// the session, 500 when saving failed (nothing changed) or a plug-in failed (the server
  /// stops changing anything; a restart resumes from the file).
  void change(httplib::Response& res, const std::function<void()>& apply) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!broken_.empty()) return reply_error(res, 500, broken_);
    try {
      apply();
    } catch (const curio::AskRequestError& e) {
      return reply_error(res, e.kind() == curio::AskRequestError::bad_reply ? 400 : 409, e.what());
    } catch (const curio::PluginError& e) {
      broken_ = std::string("stopped after a plug-in error: ") + e.what() +
                "; restart curio-ask to resume from the session file";
      return reply_error(res, 500, broken_);
    } catch (const std::exception& e) {
      return reply_error(res, 500, std::string("nothing was changed: ") + e.what());
    }
    const bool was_done = done_shown_;
    done_shown_ = d_.session().done();
    try {
      d_.export_labels();
    } catch (const std::exception& e) {
      return reply_error(res, 500, std::string("the reply is saved, but the labels file could not be written: ") + e.what());
    }
    // Once, in the terminal that started the server: the page may be closed already.
    if (done_shown_ && !was_done) print_end(end_summary(d_, opt_), true);
    reply_json(res, 200, state());
  }

  /// POST bodies must be JSON: besides catching mistakes, a cross-site page cannot send
  /// application/json without a CORS preflight, which this server never grants.
  static bool json_body(const httplib::Request& req, httplib::Response& res, nlohmann::json& out) {
    if (req.get_header_value("Content-Type").rfind("application/json", 0) != 0) {
      reply_error(res, 415, "expected Content-Type: application/json");
      return false;
    }
    out = nlohmann::json::parse(req.body.empty() ? "{}" : req.body, nullptr, false);
    if (out.is_discarded() || !out.is_object()) {
      reply_error(res, 400, "the body is not a JSON object");
      return false;
    }
    return true;
  }

  /// The page, the state, the labels and the images: nothing here changes the session.
  void route_reads() {
    server_.Get("/", [](const httplib::Request&, httplib::Response& res) {
      res.set_header("Cache-Control", "no-store");
      res.set_header("Content-Security-Policy",
                     "default-src 'self'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
                     "img-src 'self'; connect-src 'self'");
      res.set_content(curio_ask::kPage, "text/html; charset=utf-8");
    });
    server_.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
      std::lock_guard<std::mutex> lock(mutex_);
      reply_json(res, 200, state());
    });
    server_.Get("/api/labels", [this](const httplib::Request&, httplib::Response& res) {
      std::lock_guard<std::mutex> lock(mutex_);
      reply_json(res, 200, d_.session().labels_json(true));
    });
    server_.Get(R"(/image/(.*))", [this](const httplib::Request& req, httplib::Response& res) {
      serve_image(req.matches[1], res);
    });
  }

  void serve_image(const std::string& name, httplib::Response& res) const {
    // Only the dataset's own images, by their plain names: never a path.
    if (name.find('/') != std::string::npos || name.find('\\') != std::string::npos ||
        name.find("..") != std::string::npos)
      return reply_error(res, 400, "an image name is a plain file name");
    const auto it = images_.find(name);
    if (it == images_.end())
      return reply_error(res, 404, "no image named " + curio::quoted_excerpt(name) + " in the dataset");
    std::string bytes;
    try {
      bytes = curio::read_regular_file(it->second, curio::kMaxImageBytes, "image", "an image file");
    } catch (const std::exception& e) {
      return reply_error(res, 404, e.what());
    }
    res.set_header("Cache-Control", "private, max-age=3600");
    res.set_content(bytes, mime_type(name));
  }

  /// Each change names what it acts on (the question, the image it leaves), so a request a
  /// browser or proxy resends is refused (409) instead of answering the next question or
  /// skipping the next image.
  void route_changes() {
    server_.Post("/api/answer", [this](const httplib::Request& req, httplib::Response& res) {
      nlohmann::json body;
      if (!json_body(req, res, body)) return;
      const std::optional<int> id = id_field(body, "question_id");
      if (!id || !body.contains("answer") || !body["answer"].is_string())
        return reply_error(res, 400, "expected {\"question_id\": ID, \"answer\": CHOICE}: ID the "
                                     "question.id of GET /api/state, CHOICE a string");
      const std::string reply = body["answer"];
      change(res, [&] { d_.session().answer(*id, reply); });
    });
    server_.Post("/api/next", [this](const httplib::Request& req, httplib::Response& res) {
      nlohmann::json body;
      if (!json_body(req, res, body)) return;
      const std::optional<int> image = id_field(body, "image");
      if (!image)
        return reply_error(res, 400, "expected {\"image\": N}: N the image_index of GET /api/state, "
                                     "the image to leave");
      change(res, [&] { d_.session().next_image(*image); });
    });
    // A label names its image, like "next image": one resent after the person moved on is
    // refused instead of landing on the next image's object of that number.
    server_.Post("/api/label", [this](const httplib::Request& req, httplib::Response& res) {
      nlohmann::json body;
      if (!json_body(req, res, body)) return;
      const std::optional<int> image = id_field(body, "image");
      const std::optional<int> object = id_field(body, "object");
      if (!image || !object || !body.contains("concept") || !body["concept"].is_string() ||
          !body.contains("state") || !body["state"].is_string())
        return reply_error(res, 400, "expected {\"image\": N, \"object\": K, \"concept\": C, \"state\": S}: "
                                     "N the image_index of GET /api/state, K an object of its beliefs, "
                                     "C and S strings of its schema");
      const std::string concept_name = body["concept"], state = body["state"];
      change(res, [&] { d_.session().label(*image, *object, concept_name, state); });
    });
    // Undo names the reply it takes back, the last one of all (undo_id, the question of an
    // answer, or undo_label, a label, of GET /api/state): a resent undo is refused instead of
    // taking back the reply before it.
    server_.Post("/api/undo", [this](const httplib::Request& req, httplib::Response& res) {
      nlohmann::json body;
      if (!json_body(req, res, body)) return;
      const std::optional<int> question = id_field(body, "question_id");
      const std::optional<int> label = id_field(body, "label_id");
      if (question.has_value() == label.has_value())
        return reply_error(res, 400, "expected {\"question_id\": ID} (ID the undo_id of GET /api/state, "
                                     "the question whose answer to take back) or {\"label_id\": ID} "
                                     "(its undo_label, the label to take back)");
      const curio::ReplyId last{label.has_value(), label ? *label : *question};
      change(res, [&] { d_.undo(last); });
    });
  }

  /// Routing errors (404, 413, malformed requests) and exceptions get a JSON body too.
  void route_errors() {
    server_.set_error_handler(httplib::Server::HandlerWithResponse(
        [](const httplib::Request&, httplib::Response& res) {
          if (!res.body.empty()) return Handled::Unhandled;
          reply_error(res, res.status, res.status == 404 ? "not found" : "bad request");
          return Handled::Handled;
        }));
    server_.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
      std::string what = "internal error";
      try {
        if (ep) std::rethrow_exception(ep);
      } catch (const std::exception& e) {
        what = e.what();
      } catch (...) {
      }
      reply_error(res, 500, what);
    });
  }

  Dialog& d_;
  const Options& opt_;
  std::mutex mutex_;     // one request at a time changes or reads the session
  std::string broken_;   // set when a plug-in failed half-way through a change
  bool done_shown_;      // the end was printed (or the session began done)
  std::map<std::string, std::string> images_;  // the only files /image/ serves
  httplib::Server server_;
};

int run_web(Dialog& d, const Options& opt) { return WebFront(d, opt).run(); }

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
    if (httplib::Server* s = g_server.load()) {
      s->stop();
    } else {
      // Still loading: every save is atomic, nothing to finish. (A plain thread, not a
      // signal handler: unlink is safe here.)
      if (g_lock_ready) ::unlink(g_lock_file.c_str());
      std::_Exit(128 + sig);
    }
  }).detach();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"curio-ask: you are the Oracle. The agent looks at each image of a dataset, asks "
               "its policy's questions in a local web page (or the terminal with --tty), learns "
               "from your replies, and trains its visual system after each image. Every reply is "
               "saved at once; the same command resumes. docs/ask.md has the details.\n"
               "Example: curio-ask --data DIR --schema clevr --session s.json   (then open the "
               "printed address)",
               "curio-ask"};
  Options opt;
  app.add_option("--data", opt.data, "curio dataset directory (scenes.json + images/); objects "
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
  app.add_option("--experiment", opt.experiment,
                 "experiment file: --policy LABEL is its policy of that label, with its params; its "
                 "vision, protocol.rounds, protocol.dialog_end and training are used too");
  app.add_option("--param", opt.params,
                 "KEY=VALUE: set one param of the policy (repeatable), validated as in an "
                 "experiment file, e.g. --param skip_refused=true")
      ->allow_extra_args(false);
  app.add_option("--vision", opt.vision,
                 "visual system type or .so path (default: clevr_features when the dataset has "
                 "its images, else blind)");
  app.add_option("--rounds", opt.rounds, "at most this many questions per image")->capture_default_str();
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
  app.add_option("--host", opt.host, "address to listen on; anything but 127.0.0.1/localhost/::1 "
                                     "needs --token")
      ->capture_default_str();
  app.add_option("--token", opt.token,
                 "secret every request must carry (Authorization: Bearer T, or ?token=T)");
  app.add_flag("--tty", opt.tty, "ask in this terminal instead: numbered replies on stdin");
  app.add_option("--log-level", opt.log_level, "debug, info, warn or error")
      ->capture_default_str()
      ->check(CLI::IsMember({"debug", "info", "warn", "error"}));
  app.set_version_flag("--version", curio::version_line("curio-ask"));
  if (const int code = curio::parse_command_line(app, "curio-ask", argc, argv); code >= 0) return code;

  return curio::run_tool("curio-ask", [&]() -> int {
    curio::setup_logging(opt.log_level);
    if (!opt.tty && !is_loopback(opt.host) && opt.token.empty())
      throw curio::Error("--host " + opt.host + " lets other machines in: pass --token T as well "
                         "(every request must then carry it)");
    if (opt.port < 0 || opt.port > 65535) throw curio::Error("--port must be 0..65535");
    handle_stop_signals();
    // The real file, not the name it was given: the same session through a symlink is the
    // same session (one lock), and its atomic rewrites replace the file, not the link.
    opt.session = resolved(opt.session).string();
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
  });
}
