// SPDX-License-Identifier: MIT
// The metrics' names (curio/engine/config/metric.hpp).
#include <curio/engine/config/metric.hpp>

namespace curio {
namespace {

constexpr const char* kBound = "bound ";
constexpr const char* kBlindBound = "blind bound ";
constexpr const char* kShare = "share ";

bool take_prefix(std::string& text, const std::string& prefix) {
  if (text.rfind(prefix, 0) != 0) return false;
  text.erase(0, prefix.size());
  return true;
}

}  // namespace

std::string Metric::name() const {
  std::string base = kind == Kind::auc           ? "AUC"
                     : kind == Kind::recognition ? "VR@final"
                                                 : "R@" + std::to_string(k);
  switch (of) {
    case Of::policy: return base;
    case Of::bound: return kBound + base;
    case Of::blind_bound: return kBlindBound + base;
    case Of::share: return kShare + base;
  }
  return base;
}

std::optional<Metric> Metric::parse(const std::string& name) {
  std::string rest = name;
  Metric m;
  if (take_prefix(rest, kBlindBound))
    m.of = Of::blind_bound;
  else if (take_prefix(rest, kBound))
    m.of = Of::bound;
  else if (take_prefix(rest, kShare))
    m.of = Of::share;
  if (rest == "AUC") {
    m.kind = Kind::auc;
  } else if (rest == "VR@final" && m.of == Of::policy) {
    m.kind = Kind::recognition;
  } else if (rest.size() > 2 && rest.compare(0, 2, "R@") == 0 && rest.size() <= 11 &&
             rest.find_first_not_of("0123456789", 2) == std::string::npos &&
             (rest[2] != '0' || rest.size() == 3)) {
    const long long k = std::stoll(rest.substr(2));
    if (k > 2147483647LL) return std::nullopt;
    m.kind = Kind::recall;
    m.k = static_cast<int>(k);
  } else {
    return std::nullopt;
  }
  if (m.of == Of::share && m.kind != Kind::recall) return std::nullopt;
  return m;
}

}  // namespace curio
