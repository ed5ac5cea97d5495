// SPDX-License-Identifier: MIT
// Fixture: the right ABI number, but a PluginInfo of another size (a stale SDK header).
#include <curio/plugin.hpp>
extern "C" __attribute__((visibility("default"))) const curio::PluginInfo* curio_plugin_entry() {
  static const curio::PluginInfo info{CURIO_PLUGIN_ABI_VERSION,
                                      40u,
                                      curio::PluginKind::policy,
                                      "bad_size",
                                      "0",
                                      "",
                                      "",
                                      "",
                                      nullptr,
                                      nullptr};
  return &info;
}
