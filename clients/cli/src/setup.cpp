#include "setup.hpp"

#include "tseasl/core/error.hpp"

namespace tseasl::cli {

std::vector<std::filesystem::path> pluginDirs(const std::vector<std::string>& extra,
                                              const host::Config* config) {
  std::vector<std::filesystem::path> dirs(extra.begin(), extra.end());
  if (config != nullptr) dirs.insert(dirs.end(), config->plugin_dirs.begin(), config->plugin_dirs.end());
  for (const auto& d : host::defaultPluginDirs()) dirs.push_back(d);
  return dirs;
}

SearchSpaceSetup setupSearchSpace(const SetupOptions& o) {
  SearchSpaceSetup s;
  host::Config cfg;
  const bool has_config = !o.config.empty();
  if (has_config) {
    std::vector<std::string> errors;
    cfg = host::loadConfigFile(o.config, errors);
    if (!errors.empty()) throw Error(o.config + ": " + errors.front());
    const auto it = cfg.search_spaces.find(o.search_space);
    if (it == cfg.search_spaces.end()) {
      std::string known;
      for (const auto& [id, d] : cfg.search_spaces) known += (known.empty() ? "" : ", ") + id;
      throw Error("search space '" + o.search_space + "' is not in " + o.config + " (known: " + known + ")");
    }
    s.id = it->first;
    s.type = it->second.type;
    s.parameters = it->second.parameters;
    if (!o.robot.empty()) {
      const auto r = cfg.robots.find(o.robot);
      if (r == cfg.robots.end()) throw Error("robot '" + o.robot + "' is not in " + o.config);
      s.robot = r->second;
    } else if (cfg.robots.size() == 1) {
      s.robot = cfg.robots.begin()->second;
    } else if (cfg.robots.contains("warthog")) {
      s.robot = cfg.robots.at("warthog");
    } else {
      s.robot = RobotModel::warthog();
    }
  } else {
    if (!o.robot.empty() && o.robot != "warthog") {
      throw Error("robot '" + o.robot + "' needs --config (only the built-in warthog is known without one)");
    }
    s.id = o.search_space;
    s.type = o.search_space;
    s.robot = RobotModel::warthog();
  }
  for (const auto& kv : o.overrides) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw Error("--set expects key=value, got '" + kv + "'");
    plugin::ParameterValue v;
    if (!host::toParameterValue(YAML::Load(kv.substr(eq + 1)), v)) {
      throw Error("--set " + kv + ": value must be a scalar or a list of numbers");
    }
    s.parameters[kv.substr(0, eq)] = v;
  }
  s.loader = std::make_shared<host::PluginLoader>(pluginDirs(o.plugin_dirs, has_config ? &cfg : nullptr));
  s.space = s.loader->createSearchSpace(s.type);
  if (auto st = s.space->configure(s.robot, s.parameters); !st.ok()) {
    throw Error("search space '" + s.id + "' (" + s.type + "): " + st.message);
  }
  return s;
}

}  // namespace tseasl::cli
