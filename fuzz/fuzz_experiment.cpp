// SPDX-License-Identifier: MIT
// Fuzzes curio::load_experiment (curio/engine/config/experiment.hpp): YAML parsing, `extends:`,
// `--set` overrides and validation; and for every file it accepts, that the typed configuration
// the manifest records (resolved_config) reads back as an experiment file to itself.
//
// Input: the experiment file, optionally followed by a line "---set---" and then one
// "key=value" override per line. table1.yaml sits beside the file, so `extends: table1.yaml`
// (what the repository's own experiments do) resolves.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <curio/core/yaml_reader.hpp>
#include <curio/engine/config/experiment.hpp>
#include <curio/engine/host/plugin_params.hpp>
#include <curio/engine/results/manifest.hpp>

#include "fuzz_util.hpp"

namespace {

const curio::fuzz::fs::path& experiment_dir() {
  static const curio::fuzz::fs::path dir = [] {
    const auto d = curio::fuzz::scratch_dir() / "experiments";
    curio::fuzz::fs::create_directories(d);
    curio::fuzz::fs::copy_file(curio::fuzz::fs::path(CURIO_SOURCE_DIR) / "experiments/table1.yaml",
                               d / "table1.yaml");
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::string yaml = input, sets;
  const std::string marker = "---set---";
  if (input.compare(0, marker.size() + 1, marker + "\n") == 0) {
    yaml.clear();
    sets = input.substr(marker.size() + 1);
  } else if (const size_t at = input.find("\n" + marker + "\n"); at != std::string::npos) {
    yaml = input.substr(0, at + 1);
    sets = input.substr(at + marker.size() + 2);
  }
  std::vector<std::string> overrides;
  for (const std::string& line : curio::fuzz::split(sets, "\n", 64))
    if (!line.empty()) overrides.push_back(line);

  const auto path = experiment_dir() / "fuzz.yaml";
  curio::fuzz::write_file(path, yaml);
  curio::Experiment loaded;
  const bool accepted = curio::fuzz::expect_curio_errors("load_experiment", [&] {
    curio::Experiment e = curio::load_experiment(path.string(), overrides);
    loaded = e;
    // Every slot's params as an open plug-in takes them (the python policy): each value
    // typed, quoted-ness kept, lists and mappings written back as flow text.
    const std::vector<curio::ParamSpec> open = {
        {curio::kAnyOtherParam, curio::ParamType::string, "", false, ""}};
    std::vector<const curio::PluginSlot*> slots = {&e.vision, &e.oracle};
    for (const auto& p : e.policies) slots.push_back(&p);
    for (const curio::PluginSlot* slot : slots)
      for (const auto& [key, value] :
           curio::validate_params(open, slot->params, slot->file, "params", "/")) {
        const bool flow = !value.text.empty() && (value.text[0] == '[' || value.text[0] == '{');
        if (value.quoted || !flow) continue;
        // The flow text must read back (a YAML exception escapes as a finding), and writing
        // it again must give the same text: quoted scalars stay quoted, plain ones plain.
        const std::string again = curio::yaml_flow_text(YAML::Load(value.text));
        if (curio::yaml_flow_text(YAML::Load(again)) != again) __builtin_trap();
      }
  });
  if (!accepted) return 0;
  // What the manifest records must be a file curio accepts, and one that means the same.
  const nlohmann::ordered_json config = curio::resolved_config(loaded);
  YAML::Emitter written;
  written << curio::config_yaml(config);
  const auto again = experiment_dir() / "fuzz_resolved.yaml";
  curio::fuzz::write_file(again, written.c_str());
  curio::Experiment back;
  try {
    back = curio::load_experiment(again.string(), {});
  } catch (const curio::Error& e) {
    std::fprintf(stderr, "curio-fuzz: FINDING: the resolved configuration is refused: %s\n",
                 e.what());
    std::abort();
  }
  curio::fuzz::check(curio::resolved_config(back) == config,
                     "the resolved configuration does not read back to itself");
  return 0;
}
