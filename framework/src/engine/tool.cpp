// SPDX-License-Identifier: MIT
// Shared tool plumbing (curio/engine/tool.hpp).
#include <curio/engine/tool.hpp>

#include <cstdio>
#include <string>
#include <exception>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <curio/version.hpp>

namespace curio {

void setup_logging(const std::string& level) {
  auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  const spdlog::level::level_enum lv = spdlog::level::from_str(level);
  for (const char* name : {"curio.engine", "curio.loader", "curio.plugin", "curio.data"}) {
    if (spdlog::get(name)) continue;
    auto logger = std::make_shared<spdlog::logger>(name, sink);
    logger->set_pattern("[%H:%M:%S] %n: %v");
    logger->set_level(lv);
    spdlog::register_logger(logger);
  }
  auto def = std::make_shared<spdlog::logger>("curio", sink);
  def->set_pattern("[%H:%M:%S] %v");
  def->set_level(lv);
  spdlog::set_default_logger(def);
}

int run_tool(const char* tool, const std::function<int()>& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", tool, e.what());
    return 1;
  } catch (...) {
    std::fprintf(stderr, "%s: unknown error\n", tool);
    return 1;
  }
}

std::string unsigned_problem(const std::string& text) {
  const std::string expected = "expected an integer >= 0, got '" + text + "'";
  if (text.empty() || text.size() > 20) return expected;
  for (char c : text)
    if (c < '0' || c > '9') return expected;
  if (text.size() == 20 && text > "18446744073709551615") return expected + " (above 2^64 - 1)";
  return "";
}

std::string version_line(const char* tool) {
  return std::string(tool) + " " + CURIO_VERSION_STRING + " (plug-in ABI " +
         std::to_string(CURIO_PLUGIN_ABI_VERSION) + ")";
}

}  // namespace curio
