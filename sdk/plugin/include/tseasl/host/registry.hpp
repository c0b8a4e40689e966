#pragma once
// The plugins of a configuration, loaded and configured once: every search space for every robot
// its profiles pair it with, every arbiter, and the profiles resolved to them. Built by the
// server at start-up (and by `--check-config`, which reports every error without serving).
// Sessions then create their own contexts from these shared, read-only managers.

#include "tseasl/host/config.hpp"
#include "tseasl/host/plugin_loader.hpp"

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace tseasl::host {

struct LoadedPlugin {
  std::string id;    ///< the config id
  std::string type;  ///< its `plugin:` value
  std::filesystem::path file;
  plugin::ParameterMap parameters;
  std::vector<plugin::ParameterDescription> descriptions;
};

struct ResolvedProfile {
  std::string name;
  std::string search_space_id;
  std::string search_space_type;  ///< its `plugin:` value
  std::string arbiter_id;
  std::string robot_id;
  RobotModel robot;
  std::shared_ptr<plugin::SearchSpace> search_space;  ///< configured for `robot`
  std::shared_ptr<plugin::Arbiter> arbiter;           ///< configured
};

class Registry {
 public:
  /// Loads and configures everything the configuration declares. Every problem (a missing plugin
  /// file, a wrong ABI version, a plugin of the wrong kind, a parameter the plugin rejects) is
  /// appended to `errors` as "key.path: what is wrong"; profiles whose plugins failed are left
  /// out. The plugin directories are the configuration's followed by `extra_plugin_dirs`.
  static std::shared_ptr<Registry> build(const Config& config,
                                         const std::vector<std::filesystem::path>& extra_plugin_dirs,
                                         std::vector<std::string>& errors);

  /// nullptr when there is no such profile.
  [[nodiscard]] const ResolvedProfile* profile(const std::string& name) const;
  [[nodiscard]] const std::map<std::string, ResolvedProfile>& profiles() const { return profiles_; }
  [[nodiscard]] const std::vector<LoadedPlugin>& searchSpaces() const { return search_spaces_; }
  [[nodiscard]] const std::vector<LoadedPlugin>& arbiters() const { return arbiters_; }
  [[nodiscard]] const std::vector<std::filesystem::path>& pluginDirs() const { return loader_->pluginDirs(); }

 private:
  std::shared_ptr<PluginLoader> loader_;
  std::vector<LoadedPlugin> search_spaces_;
  std::vector<LoadedPlugin> arbiters_;
  std::map<std::string, ResolvedProfile> profiles_;
};

}  // namespace tseasl::host
