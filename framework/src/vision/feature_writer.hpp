// SPDX-License-Identifier: MIT
// vision/feature_writer.hpp: appends named feature values, so that an extractor's names and
// its values come from the same lines of code and can never drift apart.
#pragma once

#include <string>
#include <vector>

namespace curio::vision {

class FeatureWriter {
 public:
  /// Values go to `values`; names to `names` when it is not null (the describing pass).
  FeatureWriter(std::vector<float>& values, std::vector<std::string>* names)
      : values_(values), names_(names) {}

  void add(const char* name, double value) {
    values_.push_back(static_cast<float>(value));
    if (names_) names_->push_back(group_ + name);
  }
  /// n values named <group><prefix>.<i>, each multiplied by `scale`.
  void add_all(const char* prefix, const float* v, size_t n, double scale = 1.0) {
    for (size_t i = 0; i < n; ++i) {
      values_.push_back(static_cast<float>(v[i] * scale));
      if (names_) names_->push_back(group_ + prefix + "." + std::to_string(i));
    }
  }
  void add_all(const char* prefix, const std::vector<float>& v, double scale = 1.0) {
    add_all(prefix, v.data(), v.size(), scale);
  }
  /// Prefix of the names that follow, e.g. "color." .
  void group(const std::string& g) { group_ = g; }
  size_t size() const { return values_.size(); }

 private:
  std::vector<float>& values_;
  std::vector<std::string>* names_;
  std::string group_;
};

}  // namespace curio::vision
