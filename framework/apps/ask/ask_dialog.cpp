// SPDX-License-Identifier: MIT
// curio-ask: the dialog with its plug-ins, its session file (adopted or checked on resume)
// and lock, and the files it may write (apps/ask/ask_tool.hpp).
#include "ask_tool.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>

#include <curio/core/schema_io.hpp>
#include <curio/engine/config/tool.hpp>
#include <curio/engine/files/file_util.hpp>
#include <curio/engine/files/output_guard.hpp>
#include <curio/errors.hpp>
#include <curio/io/bounded_read.hpp>
#include <curio/io/number_text.hpp>
#include <curio/vision/image_file.hpp>

namespace curio::ask_tool {
namespace fs = std::filesystem;

std::string g_lock_file;
std::atomic<bool> g_lock_ready{false};

SessionLock::SessionLock(const std::string& session) : path_(session + ".lock") {
  const fs::path parent = fs::path(path_).parent_path();
  if (!parent.empty()) fs::create_directories(parent);
  // A holder removes the file before it lets go: a starter that locked the file just
  // removed holds a lock nobody sees, so it checks that the name is still its file.
  for (int attempt = 0;; ++attempt) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw curio::Error("cannot create '" + path_ + "': " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw curio::Error("session '" + session + "' is in use by another curio-ask (" + path_ +
                         " is locked); stop it first, or pass another --session");
    }
    struct stat held {
    }, named{};
    if (::fstat(fd_, &held) == 0 && ::stat(path_.c_str(), &named) == 0 &&
        held.st_dev == named.st_dev && held.st_ino == named.st_ino)
      break;
    ::close(fd_);
    if (attempt == 20) throw curio::Error("cannot lock '" + path_ + "': it keeps being replaced");
  }
  g_lock_file = path_;
  g_lock_ready = true;
}
SessionLock::~SessionLock() {
  ::unlink(path_.c_str());  // while still holding it: see the constructor
  ::close(fd_);
}

void require_if_present(const std::string& path, std::uintmax_t max_bytes, const std::string& what,
                        const std::string& noun) {
  if (fs::exists(path)) curio::require_regular_file(path, max_bytes, what, noun);
}

namespace {

/// The dataset, readable without labels. Sizes missing from scenes.json come from the image
/// headers: the composer needs them for "left of" / "behind" and the page for the boxes.
curio::Dataset load(const Options& opt) {
  if (!fs::is_directory(opt.data))
    throw curio::Error("--data: '" + opt.data + "' is not a directory");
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

std::optional<curio::DialogEnd> dialog_end_named(const std::string& name) {
  for (const auto end :
       {curio::DialogEnd::budget, curio::DialogEnd::all_known, curio::DialogEnd::all_confirmed})
    if (name == curio::dialog_end_name(end)) return end;
  return std::nullopt;
}

/// The dialog an experiment brings (protocol: and vision_training:), from a session file's
/// `config`: with --experiment it must agree, else it is taken; a session without it ran
/// with the defaults. `fail` throws.
void adopt_dialog(const nlohmann::json& c, bool from_experiment,
                  const std::function<void(const std::string&)>& fail,
                  curio::DialogSettings& dialog) {
  const std::string end = c.value("dialog_end", std::string("all_known"));
  const std::optional<curio::DialogEnd> saved_end = dialog_end_named(end);
  if (!saved_end) fail("has an unknown config.dialog_end " + curio::quoted_excerpt(end));
  if (from_experiment && *saved_end != dialog.dialog_end)
    fail("was made with protocol.dialog_end " + end);
  dialog.dialog_end = *saved_end;
  const double floor = c.value("threshold_floor", 0.9);
  if (from_experiment && floor != dialog.threshold_floor)
    fail("was made with protocol.threshold_floor " + curio::format_general(floor));
  dialog.threshold_floor = floor;
  const bool asked = c.value("describe_asked_concept", false);
  if (from_experiment && asked != dialog.composer.describe_asked_concept)
    fail(std::string("was made with protocol.describe_asked_concept ") +
         (asked ? "true" : "false"));
  dialog.composer.describe_asked_concept = asked;
  const auto& t = c.value("training", nlohmann::json::object());
  curio::VisionTraining saved;
  saved.enabled = t.value("enabled", saved.enabled);
  saved.steps = t.value("steps", saved.steps);
  saved.learning_rate = t.value("learning_rate", saved.learning_rate);
  saved.lr_decay = t.value("lr_decay", saved.lr_decay);
  saved.min_labels_per_state = t.value("min_labels_per_state", saved.min_labels_per_state);
  const curio::VisionTraining& w = dialog.training;
  if (from_experiment && (w.enabled != saved.enabled || w.steps != saved.steps ||
                          w.learning_rate != saved.learning_rate || w.lr_decay != saved.lr_decay ||
                          w.min_labels_per_state != saved.min_labels_per_state))
    fail("was made with another visual-system training (config.training)");
  dialog.training = saved;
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
    throw curio::Error(path +
                       ": not a curio-ask session file (no \"format\": \"curio-ask-session\")");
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
    if (!c.contains(key) || !c[key].is_number_integer())
      fail("has no integer config." + std::string(key));
    const T saved = c[key].get<T>();
    if (given && value != saved)
      fail("was made with " + std::string(option) + " " + std::to_string(saved));
    value = saved;
  };
  auto adopt_params = [&](bool given, const char* key, std::map<std::string, std::string>& value) {
    std::map<std::string, std::string> saved;
    const nlohmann::json texts = c.value(key, nlohmann::json::object());
    for (const auto& [k, v] : texts.items()) {
      if (!v.is_string())
        fail("has a config." + std::string(key) + "." + k + " that is not a string");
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
  adopt_number(app.count("--rounds") > 0 || from_experiment, "--rounds", "rounds",
               opt.dialog.rounds);
  adopt_number(app.count("--seed") > 0, "--seed", "seed", opt.seed);
  adopt_dialog(c, from_experiment, fail, opt.dialog);
}

/// The files curio-ask reads and must never write: the schema file, and every file under
/// --data. The dataset's own files (scenes.json, .curio-owner, everything in images/)
/// always count; any other is left out when it is one of curio-ask's `own` files (its
/// session, lock or labels file), which may be kept beside the dataset and resumed.
std::vector<curio::NamedPath> dataset_inputs(const Options& opt,
                                             const std::vector<std::string>& own) {
  std::vector<curio::NamedPath> in;
  // As load_schema finds it: a .yaml/.yml path, else a schema of the data directory.
  const fs::path schema(opt.schema);
  const bool is_path = schema.extension() == ".yaml" || schema.extension() == ".yml";
  in.push_back(
      {"the schema file",
       (is_path ? schema : fs::path(curio::data_directory()) / "schemas" / (opt.schema + ".yaml"))
           .string()});
  std::error_code ec;
  if (!fs::is_directory(opt.data, ec)) return in;  // load() says what is wrong with --data
  for (fs::recursive_directory_iterator
           it(opt.data, fs::directory_options::skip_permission_denied, ec),
       end;
       !ec && it != end; it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    const fs::path relative = it->path().lexically_relative(opt.data);
    const bool dataset_file =
        relative == "scenes.json" || relative == ".curio-owner" || *relative.begin() == "images";
    if (!dataset_file && std::any_of(own.begin(), own.end(), [&](const std::string& f) {
          return curio::same_file(f, it->path().string());
        }))
      continue;
    in.push_back({"a file of the dataset", it->path().string()});
  }
  return in;
}

}  // namespace

/// An output never replaces an input (curio/engine/files/output_guard.hpp): the labels file
/// (--export-labels, or the one beside the session) and the session file are checked against
/// every file curio-ask reads, before anything is written. `--export-labels S`, S the session
/// file, replaced its replies; with the dataset's scenes.json it destroyed the dataset.
void refuse_outputs_that_are_inputs(const Options& opt) {
  const curio::NamedPath labels{
      opt.export_labels.empty() ? "the labels file beside --session" : "--export-labels",
      labels_path(opt)};
  curio::refuse_outputs_on_inputs({labels}, {{"the session file", opt.session}}, "curio-ask");
  curio::refuse_outputs_on_inputs(
      {labels, {"--session", opt.session}},
      dataset_inputs(opt, {opt.session, opt.session + ".lock", labels.path}), "curio-ask");
}

/// Where the labels go: --export-labels, else beside the session file.
std::string labels_path(const Options& opt) {
  if (!opt.export_labels.empty()) return opt.export_labels;
  fs::path p(opt.session);
  return (p.parent_path() / (p.stem().string() + ".labels.json")).string();
}

void Dialog::export_labels() const {
  if (export_always || session().done())
    curio::write_file_atomic(labels_file, session().labels_json().dump(1) + "\n");
}

std::unique_ptr<LiveSession> Dialog::make_live(const nlohmann::json* file,
                                               const std::string& source) const {
  auto a = std::make_unique<LiveSession>();
  a->policy = policy->make_policy(seed);
  a->vision = vision->make_vision(seed, *data.schema);
  curio::call_plugin(vision->name(), "prepare", [&] { a->vision->prepare(data.view); });
  a->session = std::make_unique<curio::AskSession>(data, *a->policy, policy->name(), *a->vision,
                                                   vision->name(), config);
  if (file) a->session->replay(*file, source);
  const std::string path = session_file;
  a->session->set_saver(
      [path](const ojson& j) { curio::write_file_atomic(path, j.dump(1) + "\n"); });
  return a;
}

void Dialog::undo(curio::ReplyId last) {
  const nlohmann::json before = nlohmann::json::parse(session().session_before_last(last).dump());
  std::unique_ptr<LiveSession> fresh = make_live(&before, session_file + " (undo)");
  curio::write_file_atomic(session_file, fresh->session->session_json().dump(1) + "\n");
  live = std::move(fresh);
}

void start_dialog(CLI::App& app, Options& opt, Dialog& d) {
  d.data = load(opt);
  const curio::PluginRegistry registry(curio::PluginRegistry::default_directories());
  choose_plugins(app, registry, opt);
  nlohmann::json saved;
  const bool resume = fs::exists(opt.session);
  if (resume) {
    try {
      saved = nlohmann::json::parse(
          curio::read_regular_file(opt.session, kMaxSessionBytes, "session", "a session file"));
    } catch (const nlohmann::json::exception& e) {
      throw curio::Error(opt.session + ": not valid JSON (" + e.what() + ")");
    }
    adopt_session_config(saved, opt.session, d.data, app, opt);
    // A budget other than the default came from the session's first start; the default
    // still reads as the default, so a restart shows the page it showed before.
    if (!app.count("--rounds") && opt.experiment.empty() &&
        opt.dialog.rounds != Options{}.dialog.rounds)
      opt.rounds_from = "the session file";
  }
  if (opt.vision_choice.name.empty())
    opt.vision_choice.name = all_images_exist(d.data) ? "clevr_features" : "blind";
  default_checkpoint(opt.policy_choice);
  if (opt.dialog.rounds < 1) throw curio::Error("--rounds must be at least 1");

  const std::string cache = (fs::path(curio::cache_directory()) / "features").string();
  d.policy.emplace(
      bind_plugin(registry, curio::PluginKind::policy, opt.policy_choice, "--policy", cache));
  d.vision.emplace(bind_plugin(registry, curio::PluginKind::visual_system, opt.vision_choice,
                               "--vision", cache));
  d.seed = opt.seed;
  d.session_file = opt.session;
  curio::AskConfig& config = d.config;
  config.policy = opt.policy_choice.name;
  config.params = opt.policy_choice.params;
  config.vision = opt.vision_choice.name;
  config.vision_params = opt.vision_choice.params;
  config.seed = opt.seed;
  config.dialog = opt.dialog;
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

namespace {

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

}  // namespace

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
            "curio-run " + shell_word(experiment) + " --set datasets." + dataset +
                ".path=" + shell_word(fs::absolute(out).string())}},
          {"stop",
           "curio-ask keeps serving (Undo, the labels) until you stop it: Ctrl-C in its terminal"}};
}

/// The end, for a terminal: the files, the commands, and how to stop a server.
void print_end(const ojson& end, bool server) {
  std::fprintf(stderr, "curio-ask: every image is done. Written: %s and %s\n",
               end["files"][0].get<std::string>().c_str(),
               end["files"][1].get<std::string>().c_str());
  std::fprintf(
      stderr, "curio-ask: the labels as a dataset, then an experiment on it:\n  %s\n  %s\n",
      end["commands"][0].get<std::string>().c_str(), end["commands"][1].get<std::string>().c_str());
  if (server) std::fprintf(stderr, "curio-ask: %s\n", end["stop"].get<std::string>().c_str());
}

}  // namespace curio::ask_tool
