// SPDX-License-Identifier: MIT
// Plug-in loading with the checks of curio/engine/host/plugin_loader.hpp.
#include <curio/engine/host/plugin_loader.hpp>

#include <cxxabi.h>
#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <set>

#include <curio/core/yaml_reader.hpp>

namespace curio {
namespace fs = std::filesystem;
namespace {

// The host reads these two fields before trusting anything else in PluginInfo.
struct InfoPrefix {
  uint32_t abi_version;
  uint32_t info_size;
};

// dlerror() with C++ symbols demangled, and what to do about an undefined one.
std::string readable_dlerror(const std::string& err) {
  const std::string marker = "undefined symbol: ";
  const size_t at = err.find(marker);
  if (at == std::string::npos) return err;
  const size_t start = at + marker.size();
  size_t end = start;
  while (end < err.size() && err[end] != ' ' && err[end] != ',' && err[end] != '\n') ++end;
  const std::string mangled = err.substr(start, end - start);
  int status = 0;
  char* plain = abi::__cxa_demangle(mangled.c_str(), nullptr, nullptr, &status);
  std::string out = err;
  if (status == 0 && plain)
    out = err.substr(0, start) + plain + " [" + mangled + "]" + err.substr(end);
  std::free(plain);
  return out +
         "; the plug-in uses a symbol it does not link (build it with curio_add_plugin, "
         "and LINK curio::nn for <curio/nn/...>)";
}

std::string join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

std::string executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

// The plug-in being opened. A shared object's static constructors run inside dlopen, and
// one that calls exit() would end the tool with no word: an exit handler names it.
std::mutex loading_mutex;
std::string loading;

void report_exit_while_loading() {
  // No lock: the process is ending, and the loading thread is the one calling exit().
  if (!loading.empty())
    std::fprintf(stderr,
                 "curio: the process ended while loading the plug-in '%s' (its static "
                 "constructors called exit()); remove the file from the plug-in folder "
                 "or fix it\n",
                 loading.c_str());
}

}  // namespace

namespace {

// The name becomes folder names, manifest fields and report text: a plain word only. ""
// when it is one, else what is wrong, after "the plug-in's name".
std::string plugin_name_problem(const std::string& name) {
  const std::string rule =
      ", which a name cannot have (letters, digits, '_', '-' and '.' only, at most 64)";
  if (name.size() > 64) return "'" + name.substr(0, 64) + "...' has more than 64 characters" + rule;
  if (name == "." || name == "..") return "'" + name + "' is a folder name" + rule;
  for (const char ch : name) {
    const auto u = static_cast<unsigned char>(ch);
    if (std::isalnum(u) || ch == '_' || ch == '-' || ch == '.') continue;
    return "'" + (std::isprint(u) ? name : std::string("(not printable)")) + "' has " +
           (std::isprint(u) ? "'" + std::string(1, ch) + "'"
                            : std::string("a control or non-ASCII byte")) +
           rule;
  }
  return "";
}

}  // namespace

LoadedPlugin open_plugin(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw PluginLoadError(path, "cannot load '" + path + "': no such file");
  // dlopen of a FIFO or a device waits for ever; a directory gives an obscure message.
  if (!fs::is_regular_file(path, ec))
    throw PluginLoadError(path, "cannot load '" + path +
                                    "': not a regular file (a plug-in is a "
                                    "shared object, libcurio_<kind>_<name>.so)");
  static std::once_flag exit_hook;
  std::call_once(exit_hook, [] { std::atexit(report_exit_while_loading); });
  std::lock_guard<std::mutex> guard(loading_mutex);
  loading = path;
  dlerror();
  // RTLD_NOW: fail here on unresolved symbols rather than at the first call. RTLD_LOCAL:
  // plug-ins do not see each other's symbols (each links its own copy of the exported
  // libraries it uses, such as curio::nn).
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  loading.clear();
  if (!handle) {
    const char* err = dlerror();
    throw PluginLoadError(
        path, "cannot load '" + path + "': " + readable_dlerror(err ? err : "dlopen failed"));
  }
  std::shared_ptr<void> library(handle, [](void* h) { dlclose(h); });
  dlerror();
  void* symbol = dlsym(handle, CURIO_PLUGIN_ENTRY_SYMBOL);
  if (!symbol || dlerror())
    throw PluginLoadError(path, "'" + path + "' is not a curio plug-in: it exports no '" +
                                    CURIO_PLUGIN_ENTRY_SYMBOL +
                                    "' (missing CURIO_REGISTER_* line, or symbols hidden?)");
  using Entry = const void* (*)();
  const void* raw = reinterpret_cast<Entry>(symbol)();
  if (!raw) throw PluginLoadError(path, "cannot load '" + path + "': its entry returned null");
  const auto* prefix = static_cast<const InfoPrefix*>(raw);
  if (prefix->abi_version != CURIO_PLUGIN_ABI_VERSION)
    throw PluginLoadError(
        path,
        "cannot load '" + path + "': built for plug-in ABI " + std::to_string(prefix->abi_version) +
            ", this curio speaks ABI " + std::to_string(CURIO_PLUGIN_ABI_VERSION) +
            "; rebuild it with find_package(curio " + std::to_string(CURIO_VERSION_MAJOR) + ")");
  if (prefix->info_size != sizeof(PluginInfo))
    throw PluginLoadError(
        path, "cannot load '" + path + "': its PluginInfo is " + std::to_string(prefix->info_size) +
                  " bytes, this curio expects " + std::to_string(sizeof(PluginInfo)) +
                  "; rebuild it against this curio's SDK headers");
  const auto* info = static_cast<const PluginInfo*>(raw);
  if (info->kind != PluginKind::policy && info->kind != PluginKind::visual_system &&
      info->kind != PluginKind::oracle)
    throw PluginLoadError(path, "cannot load '" + path + "': unknown plug-in kind " +
                                    std::to_string(static_cast<uint32_t>(info->kind)));
  if (!info->name || !*info->name)
    throw PluginLoadError(path, "cannot load '" + path + "': the plug-in has an empty name");
  if (const std::string problem = plugin_name_problem(info->name); !problem.empty())
    throw PluginLoadError(path, "cannot load '" + path + "': the plug-in's name " + problem);
  if (!info->create || !info->destroy)
    throw PluginLoadError(path, "cannot load '" + path + "': create or destroy is null");
  LoadedPlugin p;
  p.path = fs::absolute(path).lexically_normal().string();
  p.kind = info->kind;
  p.name = info->name;
  p.version = info->version ? info->version : "";
  p.summary = info->summary ? info->summary : "";
  p.sdk_version = info->sdk_version ? info->sdk_version : "";
  p.compiler = info->compiler ? info->compiler : "";
  p.abi_version = info->abi_version;
  p.library = std::move(library);
  p.create = info->create;
  p.destroy = info->destroy;
  return p;
}

void check_plugin_kind(const LoadedPlugin& plugin, PluginKind kind) {
  if (plugin.kind != kind)
    throw PluginLoadError(plugin.path, "'" + plugin.path + "' is a " +
                                           plugin_kind_name(plugin.kind) + " plug-in ('" +
                                           plugin.name + "'), but this slot needs a " +
                                           plugin_kind_name(kind) + " plug-in");
}

PluginRegistry::PluginRegistry(std::vector<std::string> directories)
    : directories_(std::move(directories)) {
  for (const auto& dir : directories_) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string file = e.path().filename().string();
      if (file.rfind("libcurio_", 0) == 0 && e.path().extension() == ".so")
        files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());  // directory order is not stable
    candidates_.insert(candidates_.end(), files.begin(), files.end());
  }
}

void PluginRegistry::scan_all() const {
  if (scanned_) return;
  scanned_ = true;
  std::set<std::pair<PluginKind, std::string>> seen;
  for (const auto& f : candidates_) {
    try {
      LoadedPlugin p = open_plugin(f);
      if (!seen.insert({p.kind, p.name}).second) {
        rejected_.push_back({p.path, "shadowed by an earlier " +
                                         std::string(plugin_kind_name(p.kind)) + " named '" +
                                         p.name + "'"});
        continue;
      }
      plugins_.push_back(std::move(p));
    } catch (const PluginLoadError& e) {
      rejected_.push_back({f, e.what()});
    }
  }
}

const std::vector<LoadedPlugin>& PluginRegistry::plugins() const {
  scan_all();
  return plugins_;
}

const std::vector<RejectedPlugin>& PluginRegistry::rejected() const {
  scan_all();
  return rejected_;
}

std::vector<std::string> PluginRegistry::default_directories() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("CURIO_PLUGIN_PATH"); env && *env) {
    std::string s = env;
    size_t start = 0;
    while (start <= s.size()) {
      const size_t end = s.find(':', start);
      const std::string d = s.substr(start, end == std::string::npos ? end : end - start);
      if (!d.empty()) dirs.push_back(d);
      if (end == std::string::npos) break;
      start = end + 1;
    }
  }
  const std::string exe = executable_dir();
  if (!exe.empty()) {
    dirs.push_back((fs::path(exe) / ".." / "plugins").lexically_normal().string());
    dirs.push_back(
        (fs::path(exe) / ".." / "lib" / "curio" / "plugins").lexically_normal().string());
  }
#ifdef CURIO_INSTALL_PLUGIN_DIR
  dirs.push_back(CURIO_INSTALL_PLUGIN_DIR);
#endif
  return dirs;
}

std::vector<std::string> PluginRegistry::names(PluginKind kind) const {
  scan_all();
  std::vector<std::string> out;
  for (const auto& p : plugins_)
    if (p.kind == kind) out.push_back(p.name);
  std::sort(out.begin(), out.end());
  return out;
}

const LoadedPlugin& PluginRegistry::find(PluginKind kind, const std::string& name) const {
  // The file curio_add_plugin makes for this kind and name, first folder first.
  const char* prefix = kind == PluginKind::policy   ? "policy"
                       : kind == PluginKind::oracle ? "oracle"
                                                    : "vision";
  const std::string conventional = std::string("libcurio_") + prefix + "_" + name + ".so";
  for (const auto& p : direct_)
    if (p.kind == kind && p.name == name) return p;
  if (!scanned_)
    for (const auto& f : candidates_) {
      if (fs::path(f).filename() != conventional) continue;
      try {
        LoadedPlugin p = open_plugin(f);
        if (p.kind == kind && p.name == name) return direct_.emplace_back(std::move(p));
      } catch (const PluginLoadError&) {
        break;  // the scan below records why, beside everything else it finds
      }
      break;
    }
  scan_all();
  for (const auto& p : plugins_)
    if (p.kind == kind && p.name == name) return p;
  const std::vector<std::string> available = names(kind);
  std::string msg = std::string("no ") + plugin_kind_name(kind) + " named '" + name +
                    "'; available: " + (available.empty() ? "none" : join(available));
  if (const std::string hint = did_you_mean(name, available); !hint.empty())
    msg += " (" + hint.substr(2) + ")";  // "; did you mean 'x'?" -> " (did you mean 'x'?)"
  msg +=
      "; searched: " + (directories_.empty() ? std::string("nothing") : join(directories_, ":")) +
      ". For a plug-in of your own, give its file with 'path:' instead of 'type:', or add "
      "its folder to CURIO_PLUGIN_PATH";
  throw PluginLoadError("", msg);
}

LoadedPlugin resolve_plugin(const PluginRegistry& registry, PluginKind kind,
                            const std::string& name, const std::string& path) {
  if (!path.empty()) {
    LoadedPlugin plugin = open_plugin(fs::path(path).lexically_normal().string());
    check_plugin_kind(plugin, kind);
    return plugin;
  }
  return registry.find(kind, name);
}

}  // namespace curio
