// SPDX-License-Identifier: MIT
// Fixture: claims a plug-in ABI this curio does not speak.
#include <curio/plugin.hpp>
extern "C" __attribute__((visibility("default"))) const curio::PluginInfo* curio_plugin_entry() {
  static const curio::PluginInfo info{999u,
                                      sizeof(curio::PluginInfo),
                                      curio::PluginKind::policy,
                                      "bad_abi",
                                      "0",
                                      "",
                                      "",
                                      "",
                                      nullptr,
                                      nullptr};
  return &info;
}
