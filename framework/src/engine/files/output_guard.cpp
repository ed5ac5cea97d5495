// SPDX-License-Identifier: MIT
// An output never lands on an input (curio/engine/files/output_guard.hpp).
#include <curio/engine/files/output_guard.hpp>

#include <curio/errors.hpp>

namespace curio {
namespace fs = std::filesystem;
namespace {

// Whether `inner` is `outer` or lies below it, component by component.
bool within(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

std::string describe(const NamedPath& p) { return p.role + " (" + p.path + ")"; }

}  // namespace

fs::path resolved_path(const std::string& p) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(p, ec);
  if (ec) return fs::path(p).lexically_normal();
  const fs::path r = fs::weakly_canonical(absolute, ec);
  return ec ? absolute.lexically_normal() : r;
}

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec))
    return true;  // hard links and symlinks
  return resolved_path(a) == resolved_path(b);
}

void refuse_outputs_on_inputs(const std::vector<NamedPath>& outputs,
                              const std::vector<NamedPath>& inputs, const std::string& reader) {
  for (const NamedPath& out : outputs)
    for (const NamedPath& in : inputs) {
      const fs::path o = resolved_path(out.path), i = resolved_path(in.path);
      std::string clash;
      if (!out.directory && !in.directory && same_file(out.path, in.path))
        clash = "is";
      else if (!out.directory && in.directory && within(o, i))
        clash = "lies inside";
      else if (out.directory && within(i, o))
        clash = in.directory && i == o ? "is" : "holds";
      else if (out.directory && in.directory && within(o, i))
        clash = "lies inside";
      if (clash.empty()) continue;
      throw Error("the output " + describe(out) + " " + clash + " " + describe(in) +
                  ", an input of " + reader + "; writing it would overwrite or mix what " + reader +
                  " reads: choose another output path");
    }
}

}  // namespace curio
