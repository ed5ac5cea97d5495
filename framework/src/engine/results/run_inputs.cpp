// SPDX-License-Identifier: MIT
// Inputs of a run and their identity (curio/engine/results/run_inputs.hpp).
#include <curio/engine/results/run_inputs.hpp>

#include <filesystem>
#include <set>

#include <curio/engine/files/file_util.hpp>
#include <curio/engine/files/output_guard.hpp>
#include <curio/engine/results/layout.hpp>
#include <curio/errors.hpp>

namespace curio {
namespace fs = std::filesystem;

std::vector<NamedPath> run_inputs(
    const Experiment& e, const std::vector<std::pair<std::string, const BoundPlugin*>>& slots,
    const std::vector<const Dataset*>& datasets) {
  std::vector<NamedPath> in;
  in.push_back({"the experiment file", e.file, false});
  if (!e.extends_file.empty()) in.push_back({"its extends: base", e.extends_file, false});
  for (const Dataset* d : datasets) in.push_back({"dataset '" + d->name + "'", d->directory, true});
  for (const auto& [slot, plugin] : slots) {
    in.push_back({slot + " plug-in", plugin->plugin().path, false});
    for (const auto& [key, value] : plugin->config(0).values) {
      std::error_code ec;
      if (value.type != ParamType::path || value.text.empty() ||
          !fs::is_regular_file(value.text, ec))
        continue;
      const std::string role = slot + ".params." + key;
      in.push_back({role, value.text, false});
      if (fs::is_regular_file(checkpoint_sidecar(value.text), ec))
        in.push_back({role + " sidecar", checkpoint_sidecar(value.text), false});
    }
  }
  return in;
}

nlohmann::ordered_json input_identity(const std::vector<NamedPath>& inputs,
                                      const std::vector<const Dataset*>& datasets) {
  nlohmann::ordered_json id;
  id["datasets"] = nlohmann::ordered_json::object();
  for (const Dataset* d : datasets) {
    nlohmann::ordered_json j;
    j["scenes_sha256"] = sha256_file((fs::path(d->directory) / "scenes.json").string());
    // One hash over every image's name and hash: a swapped or edited image changes it.
    std::string list;
    int present = 0;
    for (const ImageRef& image : d->view.images) {
      std::error_code ec;
      const bool there = fs::is_regular_file(image.image_path, ec);
      present += there;
      list += fs::path(image.image_path).filename().string() + " " +
              (there ? sha256_file(image.image_path) : std::string("absent")) + "\n";
    }
    j["images"] = present;
    j["images_sha256"] = sha256_hex(list);
    id["datasets"][d->name] = j;
  }
  id["files"] = nlohmann::ordered_json::object();
  for (const NamedPath& p : inputs) {
    if (p.directory || p.role.find(".params.") == std::string::npos) continue;
    id["files"][p.role] = {{"path", resolved_path(p.path).string()},
                           {"sha256", sha256_file(p.path)}};
  }
  return id;
}

std::string input_difference(const nlohmann::json& before, const nlohmann::json& now) {
  if (!before.is_object()) return "the earlier run recorded no input hashes (an older curio)";
  std::string out;
  auto add = [&](const std::string& s) { out += (out.empty() ? "" : "; ") + s; };
  auto short_hash = [](const nlohmann::json& h) {
    return h.is_string() ? h.get<std::string>().substr(0, 12) : std::string("none");
  };
  const nlohmann::json none = nlohmann::json::object();
  for (const char* group : {"datasets", "files"}) {
    const nlohmann::json& b = before.contains(group) ? before[group] : none;
    const nlohmann::json& n = now.contains(group) ? now[group] : none;
    std::set<std::string> names;
    for (auto it = b.begin(); it != b.end(); ++it) names.insert(it.key());
    for (auto it = n.begin(); it != n.end(); ++it) names.insert(it.key());
    for (const std::string& name : names) {
      const std::string what = std::string(group) == "datasets" ? "dataset '" + name + "'" : name;
      if (!b.contains(name)) {
        add(what + " is new");
        continue;
      }
      if (!n.contains(name)) {
        add(what + " is no longer read");
        continue;
      }
      for (const char* field : {"scenes_sha256", "images_sha256", "sha256"}) {
        if (!b[name].contains(field) && !n[name].contains(field)) continue;
        const nlohmann::json bh = b[name].value(field, nlohmann::json()),
                             nh = n[name].value(field, nlohmann::json());
        if (bh == nh) continue;
        const std::string part = std::string(field) == "scenes_sha256"   ? ": scenes.json changed"
                                 : std::string(field) == "images_sha256" ? ": its images changed"
                                                                         : " changed";
        add(what + part + " (sha256 " + short_hash(bh) + "... -> " + short_hash(nh) + "...)");
      }
    }
  }
  return out;
}

}  // namespace curio
