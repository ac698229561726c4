// Plugins by name: built-ins registered in code, external ones loaded from shared libraries.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/services.h"
#include "engine/simulation.h"
#include "scenario.pb.h"

namespace ttsim {

/// What a plugin factory gets: its own spec and the whole (validated) scenario.
struct PluginArgs {
  const proto::PluginSpec& spec;
  const proto::Scenario& scenario;
  std::string scenario_dir;  ///< for resolving relative paths
  /// What the world lends to plugins (the arm as "arm"); null when there is no world.
  const Services* services = nullptr;
};

using PluginFactory = std::function<std::unique_ptr<Component>(const PluginArgs&)>;

class PluginRegistry {
 public:
  /// @throws std::logic_error if `type` is already registered.
  void add(const std::string& type, std::string description, PluginFactory factory);
  bool has(const std::string& type) const { return entries_.count(type) > 0; }
  /// Built-in types and their one-line descriptions, sorted by name.
  std::vector<std::pair<std::string, std::string>> list() const;

  /// Instantiate a plugin from its spec: a built-in by `type`, or from `library`.
  /// @throws std::runtime_error naming the plugin and the problem (unknown type, library
  ///         not found, missing entry point, ABI mismatch, creation failure).
  std::unique_ptr<Component> create(const PluginArgs& args) const;

 private:
  struct Entry {
    std::string description;
    PluginFactory factory;
  };
  std::map<std::string, Entry> entries_;
};

/// Load a plugin from a shared library exporting ttsim_plugin_entry (plugin_abi.h).
/// @throws std::runtime_error on any loading problem.
std::unique_ptr<Component> loadExternalPlugin(const std::string& library_path,
                                              const proto::PluginSpec& spec);

/// SHA-256 (hex) of a file's bytes, for the run manifest.
std::string fileSha256(const std::string& path);

}  // namespace ttsim
