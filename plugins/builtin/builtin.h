// The built-in plugins, registered by name.
#pragma once

#include "engine/plugin_registry.h"

namespace ttsim::plugins {

/// Register every built-in plugin type in `registry`.
void registerBuiltins(PluginRegistry& registry);

/// A registry holding the built-ins (built once, read-only afterwards; thread-safe to read).
const PluginRegistry& builtinRegistry();

}  // namespace ttsim::plugins
