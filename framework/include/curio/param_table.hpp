// SPDX-License-Identifier: MIT
// curio/param_table.hpp: a plug-in's parameters declared once, each with its type, the member
// it sets and its range, as OMPL declares a planner's: param_specs() and configure() both come
// from the table, and a parameter's default is its member's initial value, written once.
//
//   class MyPolicy final : public curio::Policy {
//    public:
//     MyPolicy() { params_.number("rate", &rate_, "probability of a one-hop question", 0, 1); }
//     std::vector<curio::ParamSpec> param_specs() const override { return params_.specs(); }
//     void configure(const curio::PluginConfig& c) override { params_.configure(c); }
//    private:
//     double rate_ = 0.5;
//     curio::ParamTable params_;  // after the members it points into
//   };
//
// Header-only: it builds the ParamSpecs the host already reads, so the ABI is unchanged.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <curio/params.hpp>

namespace curio {

/// The parameters of one plug-in object, each bound to a member of it. The table points
/// into its object, so neither is copied (ParamTable is not copyable, nor is its owner).
class ParamTable {
 public:
  ParamTable() = default;
  ParamTable(const ParamTable&) = delete;
  ParamTable& operator=(const ParamTable&) = delete;

  ParamTable& boolean(std::string name, bool* member, std::string doc) {
    return add(
        {std::move(name), ParamType::boolean, "", false, std::move(doc)},
        [member] { return std::string(*member ? "true" : "false"); },
        [member](const PluginConfig& c, const std::string& key) { *member = c.get_bool(key); });
  }

  /// An integer in [lo, hi]; outside it configure() refuses the value, naming the param.
  template <class Int>
  ParamTable& integer(std::string name, Int* member, std::string doc,
                      long long lo = std::numeric_limits<Int>::min(),
                      long long hi = std::numeric_limits<Int>::max()) {
    return add(
        {std::move(name), ParamType::integer, "", false, std::move(doc)},
        [member] { return std::to_string(static_cast<long long>(*member)); },
        [member, lo, hi](const PluginConfig& c, const std::string& key) {
          const int64_t v = c.get_int(key);
          if (v < lo || v > hi) throw c.error(key, range_text(lo, hi));
          *member = static_cast<Int>(v);
        });
  }

  /// A number in [lo, hi] (an integer reads as one); outside it configure() refuses the value.
  ParamTable& number(std::string name, double* member, std::string doc,
                     double lo = -std::numeric_limits<double>::infinity(),
                     double hi = std::numeric_limits<double>::infinity()) {
    return add(
        {std::move(name), ParamType::number, "", false, std::move(doc)},
        [member] { return shortest(*member); },
        [member, lo, hi](const PluginConfig& c, const std::string& key) {
          const double v = c.get_double(key);
          if (!(v >= lo && v <= hi)) throw c.error(key, range_text(lo, hi));
          *member = v;
        });
  }

  /// Text as written (ParamType::string); `required`: no default, the experiment must give it.
  ParamTable& text(std::string name, std::string* member, std::string doc, bool required = false) {
    return text_param(ParamType::string, std::move(name), member, std::move(doc), required);
  }

  /// One of a fixed set of words (ParamType::string), each standing for a value of the member
  /// (an enum, typically); any other text is refused, naming the words in order.
  template <class Value>
  ParamTable& choice(std::string name, Value* member, std::string doc,
                     std::vector<std::pair<std::string, Value>> words) {
    return add(
        {std::move(name), ParamType::string, "", false, std::move(doc)},
        [member, words] {
          for (const auto& [word, value] : words)
            if (value == *member) return word;
          return std::string();
        },
        [member, words](const PluginConfig& c, const std::string& key) {
          const std::string written = c.get_string(key);
          for (const auto& [word, value] : words)
            if (word == written) {
              *member = value;
              return;
            }
          std::string expected;
          for (size_t i = 0; i < words.size(); ++i)
            expected += (i == 0 ? "" : i + 1 == words.size() ? " or " : ", ") + words[i].first;
          throw c.error(key, "expected " + expected + ", got '" + written + "'");
        });
  }
  /// A choice whose member holds the word itself.
  ParamTable& choice(std::string name, std::string* member, std::string doc,
                     const std::vector<std::string>& words) {
    std::vector<std::pair<std::string, std::string>> same;
    for (const std::string& w : words) same.emplace_back(w, w);
    return choice<std::string>(std::move(name), member, std::move(doc), std::move(same));
  }

  /// A file, resolved by the host against the experiment file's folder; `required`: no
  /// default, the experiment must name one.
  ParamTable& path(std::string name, std::string* member, std::string doc, bool required = false) {
    return text_param(ParamType::path, std::move(name), member, std::move(doc), required);
  }

  /// Any key not declared is accepted (kAnyOtherParam) and left in PluginConfig::values for
  /// the plug-in to read (the python policy hands them to its class).
  ParamTable& any_other(std::string doc) {
    return add(
        {kAnyOtherParam, ParamType::string, "", false, std::move(doc)},
        [] { return std::string(); }, [](const PluginConfig&, const std::string&) {});
  }

  /// Every declared param in declaration order, its default the member's value now (before
  /// configure(): its initialiser).
  std::vector<ParamSpec> specs() const {
    std::vector<ParamSpec> out;
    for (const Entry& e : entries_) {
      ParamSpec s = e.spec;
      if (!s.required) s.default_value = e.default_text();
      out.push_back(std::move(s));
    }
    return out;
  }

  /// Sets every member from `config`'s validated values, in declaration order.
  void configure(const PluginConfig& config) const {
    for (const Entry& e : entries_) e.set(config, e.spec.name);
  }

 private:
  struct Entry {
    ParamSpec spec;
    std::function<std::string()> default_text;
    std::function<void(const PluginConfig&, const std::string&)> set;
  };

  // A string or path param: its text as given ("" when a required one is not there yet).
  ParamTable& text_param(ParamType type, std::string name, std::string* member, std::string doc,
                         bool required) {
    return add(
        {std::move(name), type, "", required, std::move(doc)}, [member] { return *member; },
        [member](const PluginConfig& c, const std::string& key) {
          *member = c.has(key) ? c.get_string(key) : std::string();
        });
  }

  ParamTable& add(ParamSpec spec, std::function<std::string()> default_text,
                  std::function<void(const PluginConfig&, const std::string&)> set) {
    entries_.push_back({std::move(spec), std::move(default_text), std::move(set)});
    return *this;
  }

  // The shortest text that reads back as `v`, in no locale (std::to_chars).
  static std::string shortest(double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
  }
  static std::string range_text(double lo, double hi) {
    if (std::isinf(hi)) return "must be >= " + shortest(lo);
    if (std::isinf(lo)) return "must be <= " + shortest(hi);
    return "must lie in [" + shortest(lo) + ", " + shortest(hi) + "]";
  }
  static std::string range_text(long long lo, long long hi) {
    return "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  }

  std::vector<Entry> entries_;
};

}  // namespace curio
