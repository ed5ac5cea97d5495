// SPDX-License-Identifier: MIT
// curio/engine/config/config_fields.hpp: the typed field tables behind experiment files. Each YAML
// section is one Section<T>: a list of fields (key, member, default, doc, check) that reads
// a mapping into a struct T. Parsing, the known-key lists and their "did you mean", --set's
// type checks and experiments/KEYS.md all come from these tables. A field's default is the
// member initialiser of T, and its KEYS.md text is printed from that value. Each field also
// writes its value back, typed (numbers, booleans, lists), which is how a results manifest
// records the configuration a run used (resolved_config, experiment.hpp).
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <curio/core/yaml_reader.hpp>

namespace curio {

struct Experiment;
struct PluginSlot;

/// One documented key, as KEYS.md and --set see it ("*" stands for any dataset name).
struct FieldDoc {
  std::string key;
  std::string type;
  std::string default_text;
  std::string doc;
  /// Whether the key can change what a run computes. Those that cannot (where results go,
  /// the thread count) are left out of the computation hash, so a run with another output
  /// path or thread count still resumes and merges (computation_hash, manifest.hpp).
  bool affects_results = true;
};

/// A field reads its key of a section's mapping into its struct (and checks it). The
/// experiment read so far is the context of checks that name other sections.
template <class T>
struct Field {
  using Reader = std::function<void(const YamlMap&, T&, const Experiment&)>;
  /// Writes the value `read` produced under the field's key of its section's object, typed,
  /// so that reading the written object back gives the same value; a key that holds nothing
  /// of its own once read (extends:, an older spelling) writes nothing.
  using Writer = std::function<void(const T&, nlohmann::ordered_json&)>;
  FieldDoc doc;
  std::string old_key;  ///< an older name still read (sections only), or ""
  Reader read;
  Writer write;
  std::vector<FieldDoc> children;  ///< a mapping's keys, relative to this one (flattened)
};

/// One YAML mapping read into a T: its fields in order, then `check` across fields.
template <class T>
struct Section {
  using Check = std::function<void(const YamlMap&, T&, const Experiment&)>;
  std::vector<Field<T>> fields;
  bool T::*present = nullptr;  ///< set when the section is written at all
  Check check;

  explicit Section(std::vector<Field<T>> f, bool T::*p = nullptr, Check c = {})
      : fields(std::move(f)), present(p), check(std::move(c)) {}

  /// The keys of this mapping, as YamlMap checks them.
  std::vector<std::string> keys() const {
    std::vector<std::string> out;
    for (const auto& f : fields) out.push_back(f.doc.key);
    return out;
  }
  /// Every key below this mapping, flattened with dotted keys, in table order.
  std::vector<FieldDoc> docs() const {
    std::vector<FieldDoc> out;
    for (const auto& f : fields) {
      out.push_back(f.doc);
      for (FieldDoc c : f.children) {
        c.key = f.doc.key + "." + c.key;
        c.affects_results = c.affects_results && f.doc.affects_results;
        out.push_back(c);
      }
    }
    return out;
  }
  void read(const YamlMap& m, T& into, const Experiment& e) const {
    if (present) into.*present = true;
    for (const auto& f : fields) f.read(m, into, e);
    if (check) check(m, into, e);
  }
  /// The mapping `read` would read `from` out of, every key with its value (defaults too).
  nlohmann::ordered_json write(const T& from) const {
    nlohmann::ordered_json out = nlohmann::ordered_json::object();
    for (const auto& f : fields) f.write(from, out);
    return out;
  }
};

// ---- defaults as KEYS.md prints them ---------------------------------------------------

std::string default_text(long long v);
std::string default_text(double v);
std::string default_text(bool v);
std::string default_text(const std::string& v);
std::string default_text(const std::vector<int>& v);

// ---- checks with the messages the tests pin -------------------------------------------

/// An integer key's allowed range; `why` is added to the message ("expected 1..10, got 0 (why)").
struct IntRange {
  long long lo = std::numeric_limits<int>::min();
  long long hi = std::numeric_limits<int>::max();
  std::string why;
  IntRange() = default;
  IntRange(long long low, long long high, std::string reason = "")
      : lo(low), hi(high), why(std::move(reason)) {}
};
/// Reads an integer key within `range` before any narrowing cast can wrap it.
long long read_int_in_range(const YamlMap& m, const std::string& key, long long fallback,
                            const IntRange& range);
using IntCheck = std::function<void(const YamlMap&, const std::string&, long long)>;
using NumberCheck = std::function<void(const YamlMap&, const std::string&, double)>;
void must_be_positive(const YamlMap& m, const std::string& key, long long v);
void must_be_non_negative(const YamlMap& m, const std::string& key, long long v);
/// An Adam step size in (0, 1]: above 1 the weights leave any useful range in one step
/// (1e300 made every prediction NaN, and the visual system silently stopped learning).
void must_be_learning_rate(const YamlMap& m, const std::string& key, double v);

// ---- field factories -------------------------------------------------------------------

/// The writer of a member that is written back as it is held (a number, a string, a list).
template <class T, class M>
typename Field<T>::Writer write_member(const char* key, M T::*member) {
  return [key = std::string(key), member](const T& t, nlohmann::ordered_json& out) {
    out[key] = t.*member;
  };
}

template <class T, class M>
Field<T> int_field(const char* key, M T::*member, const char* doc, IntCheck check = {},
                   IntRange range = {}) {
  Field<T> f;
  f.doc = {key, "integer", default_text(static_cast<long long>(T{}.*member)), doc};
  f.read = [key = std::string(key), member, check, range](const YamlMap& m, T& t,
                                                          const Experiment&) {
    const long long v = read_int_in_range(m, key, static_cast<long long>(t.*member), range);
    t.*member = static_cast<M>(v);
    if (check) check(m, key, v);
  };
  f.write = write_member(key, member);
  return f;
}

template <class T>
Field<T> number_field(const char* key, double T::*member, const char* doc, NumberCheck check = {}) {
  Field<T> f;
  f.doc = {key, "number", default_text(T{}.*member), doc};
  f.read = [key = std::string(key), member, check](const YamlMap& m, T& t, const Experiment&) {
    t.*member = m.get_double(key, t.*member);
    if (check) check(m, key, t.*member);
  };
  f.write = write_member(key, member);
  return f;
}

template <class T>
Field<T> bool_field(const char* key, bool T::*member, const char* doc) {
  Field<T> f;
  f.doc = {key, "boolean", default_text(T{}.*member), doc};
  f.read = [key = std::string(key), member](const YamlMap& m, T& t, const Experiment&) {
    t.*member = m.get_bool(key, t.*member);
  };
  f.write = write_member(key, member);
  return f;
}

/// A field whose reading is its own (lists, enums, names checked against other sections),
/// and so its writing. `default_doc` describes a default that is no single value ("(first
/// policy)").
template <class T>
Field<T> custom_field(const char* key, const char* type, std::string default_doc, const char* doc,
                      typename Field<T>::Reader read, typename Field<T>::Writer write) {
  Field<T> f;
  f.doc = {key, type, std::move(default_doc), doc};
  f.read = std::move(read);
  f.write = std::move(write);
  return f;
}

/// Like write_member, but an empty value (no dataset named, no file) leaves the key out.
template <class T>
typename Field<T>::Writer write_unless_empty(const char* key, std::string T::*member) {
  return [key = std::string(key), member](const T& t, nlohmann::ordered_json& out) {
    if (!(t.*member).empty()) out[key] = t.*member;
  };
}
/// The writer of a key that holds nothing once read (extends:, an older spelling).
template <class T>
typename Field<T>::Writer writes_nothing() {
  return [](const T&, nlohmann::ordered_json&) {};
}

/// `f`, marked as a key that cannot change what a run computes (FieldDoc::affects_results).
template <class T>
Field<T> outside_the_computation(Field<T> f) {
  f.doc.affects_results = false;
  return f;
}

std::string previous_section_name(const std::string& name);  // below, with the renames

/// A nested mapping read into `member` by `section` when it is written (under its key, or
/// under the name it had before, renamed_sections(); errors then name the key as written).
template <class T, class S>
Field<T> section_field(const char* key, S T::*member, const Section<S>& section, const char* doc) {
  Field<T> f;
  f.doc = {key, "mapping", "", doc};
  f.old_key = previous_section_name(key);
  f.children = section.docs();
  const std::vector<std::string> known = section.keys();
  f.read = [f_key = f.doc.key, f_old = f.old_key, member, &section, known](const YamlMap& m, T& t,
                                                                           const Experiment& e) {
    const std::string written = m.has(f_key)                       ? f_key
                                : (!f_old.empty() && m.has(f_old)) ? f_old
                                                                   : "";
    if (written.empty()) return;
    const YamlMap sub(m.file(), m.required(written), m.key_path(written), known);
    section.read(sub, t.*member, e);
  };
  // A section that records whether it was written (policy_training:) is written back only then.
  f.write = [f_key = f.doc.key, member, &section](const T& t, nlohmann::ordered_json& out) {
    if (section.present && !((t.*member).*(section.present))) return;
    out[f_key] = section.write(t.*member);
  };
  return f;
}

// ---- paths and checkpoints -------------------------------------------------------------

/// Where a path written in an experiment file points: as written when absolute, else
/// against `base_dir` (the experiment file's folder), lexically normal. Every path key and
/// every plug-in param of type path is resolved by this one function.
std::string resolve_experiment_path(const std::string& base_dir, const std::string& written);

/// A YAML node as JSON with every scalar its text (the types of plug-in params are the
/// plug-in's, and an experiment file's text is what the computation hash is taken of).
nlohmann::ordered_json yaml_as_json(const YAML::Node& node);

// ---- renamed sections ------------------------------------------------------------------

/// A top-level section that was renamed for what it configures.
struct RenamedSection {
  const char* name;      ///< vision_training, vision_pretraining, policy_training
  const char* old_name;  ///< training, pretrain, train
};
const std::vector<RenamedSection>& renamed_sections();
/// The name a renamed section had before ("" for any other key).
std::string previous_section_name(const std::string& name);
/// The current name of a top-level key (an old name gives its new one; others as given).
std::string current_section_name(const std::string& key);
/// The name the computation hash spells a top-level key with: the old one, so that results
/// computed before the rename still resume and merge with files that use the new names.
std::string hashed_section_name(const std::string& key);

}  // namespace curio
