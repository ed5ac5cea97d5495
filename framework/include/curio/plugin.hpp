// SPDX-License-Identifier: MIT
// curio/plugin.hpp: the plug-in SDK umbrella header; a plug-in includes only this.
#pragma once

#include <curio/errors.hpp>
#include <curio/oracle.hpp>
#include <curio/params.hpp>
#include <curio/plugin_abi.hpp>
#include <curio/policy.hpp>
#include <curio/rng.hpp>
#include <curio/version.hpp>
#include <curio/visual_system.hpp>
