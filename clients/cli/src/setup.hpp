#pragma once
// Resolving a search space for offline use: from a configuration file (an id in search_spaces,
// with its parameters and a robot) or from a plugin type with defaults, plus --set overrides.

#include "tseasl/host/config.hpp"
#include "tseasl/host/plugin_loader.hpp"

#include <memory>
#include <string>
#include <vector>

namespace tseasl::cli {

struct SearchSpaceSetup {
  std::string id;  ///< config id, or the plugin type when no config was given
  std::string type;
  RobotModel robot;
  plugin::ParameterMap parameters;
  std::shared_ptr<host::PluginLoader> loader;
  std::shared_ptr<plugin::SearchSpace> space;  ///< configured
};

struct SetupOptions {
  std::string config;  ///< optional YAML file
  std::string search_space = "state_lattice";
  std::string robot;                     ///< robot id in the config (default: its only robot, or warthog)
  std::vector<std::string> plugin_dirs;  ///< extra directories
  std::vector<std::string> overrides;    ///< key=value parameter overrides
};

/// Loads and configures the search space; throws tseasl::Error naming what is wrong.
[[nodiscard]] SearchSpaceSetup setupSearchSpace(const SetupOptions& options);

/// The plugin directories: the given ones, the configuration's, then the default one.
[[nodiscard]] std::vector<std::filesystem::path> pluginDirs(const std::vector<std::string>& extra,
                                                            const host::Config* config);

}  // namespace tseasl::cli
