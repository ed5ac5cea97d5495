// SPDX-License-Identifier: MIT
// curio-ask: the plug-ins a person meets, from --policy, --vision and --param or from an
// experiment's slot (apps/ask/ask_tool.hpp).
#include "ask_tool.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include <curio/core/schema_io.hpp>
#include <curio/engine/config/config_fields.hpp>
#include <curio/engine/config/experiment.hpp>
#include <curio/engine/config/tool.hpp>
#include <curio/errors.hpp>

namespace curio::ask_tool {
namespace fs = std::filesystem;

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
std::vector<curio::ParamSpec> param_specs(const curio::PluginRegistry& registry,
                                          curio::PluginKind kind, const PluginChoice& choice,
                                          const std::string& option) {
  const curio::PluginSlot slot = slot_of(choice, option);
  curio::LoadedPlugin plugin;
  try {
    plugin = curio::resolve_plugin(registry, kind, slot.type, slot.path);
  } catch (const curio::PluginLoadError& e) {
    throw curio::PluginLoadError(e.path(), option + ": " + e.what());
  }
  return curio::call_plugin(plugin.name, "param_specs", [&] {
    return kind == curio::PluginKind::policy
               ? curio::instantiate<curio::Policy>(plugin)->param_specs()
               : curio::instantiate<curio::VisualSystem>(plugin)->param_specs();
  });
}

/// Sets one param; a relative path is taken from `base_dir` (the experiment file's folder
/// for its params, the current one for --param) by the experiment's own rule, made absolute
/// so that the session file resumes from any folder.
void set_param(PluginChoice& choice, const std::vector<curio::ParamSpec>& specs,
               const std::string& key, const std::string& text, const fs::path& base_dir) {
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
  if (policy.name != "learned" || policy.params.count("checkpoint") ||
      policy.params.count("random_init"))
    return;
  const std::string ckpt = shipped_checkpoint();
  if (ckpt.empty())
    throw curio::Error(
        "--policy learned needs a checkpoint: pass --param checkpoint=FILE (the shipped "
        "experiments/checkpoints/learned.ckpt is not under " +
        curio::data_directory() + "), or --policy entropy");
  policy.params["checkpoint"] = ckpt;
  std::fprintf(stderr,
               "curio-ask: policy learned with the shipped checkpoint %s (--param checkpoint=FILE "
               "for another)\n",
               ckpt.c_str());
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
      throw curio::Error("--experiment needs --policy LABEL, one of the experiment's policies: " +
                         labels);
    const auto slot =
        std::find_if(exp.policies.begin(), exp.policies.end(),
                     [&](const curio::PluginSlot& p) { return p.label == opt.policy; });
    if (slot == exp.policies.end())
      throw curio::Error(opt.experiment + ": no policy labelled '" + opt.policy +
                         "'; its labels: " + labels);
    auto name_of = [](const curio::PluginSlot& p) { return p.path.empty() ? p.type : p.path; };
    opt.policy_choice = choice_of(
        *slot, param_specs(registry, curio::PluginKind::policy, {name_of(*slot), {}}, slot->where),
        exp.base_dir);
    if (!app.count("--vision") && !name_of(exp.vision).empty())
      opt.vision_choice = choice_of(exp.vision,
                                    param_specs(registry, curio::PluginKind::visual_system,
                                                {name_of(exp.vision), {}}, exp.vision.where),
                                    exp.base_dir);
    if (!exp.evaluate.empty()) opt.experiment_dataset = exp.evaluate.front();
    const int rounds = opt.dialog.rounds;
    opt.dialog = exp.dialog_settings();
    if (app.count("--rounds")) opt.dialog.rounds = rounds;
    opt.policy_label = opt.policy;
  }
  if (opt.params.empty()) return;
  const auto specs =
      param_specs(registry, curio::PluginKind::policy, opt.policy_choice, "--policy");
  for (const std::string& kv : opt.params) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw curio::Error("--param " + curio::quoted_excerpt(kv) +
                         ": expected KEY=VALUE (e.g. skip_refused=true)");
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

}  // namespace curio::ask_tool
