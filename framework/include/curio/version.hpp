// SPDX-License-Identifier: MIT
// curio/version.hpp: the package version and the plug-in ABI version.
#pragma once

/// Package version (semver). The major version moves with CURIO_PLUGIN_ABI_VERSION.
#define CURIO_VERSION_MAJOR 3
#define CURIO_VERSION_MINOR 0
#define CURIO_VERSION_PATCH 0
#define CURIO_VERSION_STRING "3.0.0"

/// Bumped on any change to an SDK header that a plug-in compiles against (types crossing
/// the plug-in boundary, virtual tables, PluginInfo). Hosts refuse plug-ins built for another.
/// 2: Policy::take_update / apply_updates, PolicyTraits::batch_trainable and
/// EpisodeInfo::defer_update (synchronous batch training).
/// 3: ParamValue::quoted (a quoted YAML scalar stays a string for the plug-ins that type
/// values themselves, such as the python policy).
#define CURIO_PLUGIN_ABI_VERSION 3u
