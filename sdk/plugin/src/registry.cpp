#include "tseasl/host/registry.hpp"

#include "tseasl/core/error.hpp"

#include <set>
#include <utility>

namespace tseasl::host {

namespace {

/// The robots each search space is used with; a search space no profile uses is still configured
/// (with the configuration's first robot, or the Warthog) so that its parameters are checked.
std::map<std::string, std::set<std::string>> robotsPerSearchSpace(const Config& config) {
  std::map<std::string, std::set<std::string>> out;
  for (const auto& [name, p] : config.profiles) {
    if (config.search_spaces.contains(p.search_space) && config.robots.contains(p.robot)) {
      out[p.search_space].insert(p.robot);
    }
  }
  for (const auto& [id, d] : config.search_spaces) {
    if (!out.contains(id))
      out[id].insert(config.robots.empty() ? std::string() : config.robots.begin()->first);
  }
  return out;
}

}  // namespace

std::shared_ptr<Registry> Registry::build(const Config& config,
                                          const std::vector<std::filesystem::path>& extra_plugin_dirs,
                                          std::vector<std::string>& errors) {
  auto reg = std::shared_ptr<Registry>(new Registry());
  std::vector<std::filesystem::path> dirs = config.plugin_dirs;
  dirs.insert(dirs.end(), extra_plugin_dirs.begin(), extra_plugin_dirs.end());
  try {
    reg->loader_ = std::make_shared<PluginLoader>(dirs);
  } catch (const Error& e) {
    errors.push_back(std::string("plugin_dirs: ") + e.what());
    reg->loader_ = std::make_shared<PluginLoader>(std::vector<std::filesystem::path>{});
    return reg;
  }

  // (search space id, robot id) -> configured manager.
  std::map<std::pair<std::string, std::string>, std::shared_ptr<plugin::SearchSpace>> spaces;
  for (const auto& [id, robots] : robotsPerSearchSpace(config)) {
    const PluginDeclaration& decl = config.search_spaces.at(id);
    const std::string key = "search_spaces." + id;
    LoadedPlugin info{id, decl.type, {}, decl.parameters, {}};
    try {
      info.file = reg->loader_->find(decl.type);
    } catch (const Error& e) {
      errors.push_back(key + ".plugin: " + e.what());
      continue;
    }
    bool loaded = true;
    for (const auto& robot_id : robots) {
      std::shared_ptr<plugin::SearchSpace> space;
      try {
        space = reg->loader_->createSearchSpaceFromFile(info.file);
      } catch (const Error& e) {
        errors.push_back(key + ".plugin: " + e.what());
        loaded = false;
        break;
      }
      const RobotModel robot = robot_id.empty() ? RobotModel::warthog() : config.robots.at(robot_id);
      if (auto st = space->configure(robot, decl.parameters); !st.ok()) {
        errors.push_back(key + ": " + st.message +
                         (robot_id.empty() ? "" : " (with robot '" + robot_id + "')"));
        loaded = false;
        break;
      }
      info.descriptions = space->describeParameters();
      spaces[{id, robot_id}] = std::move(space);
    }
    if (loaded) reg->search_spaces_.push_back(std::move(info));
  }

  std::map<std::string, std::shared_ptr<plugin::Arbiter>> arbiters;
  for (const auto& [id, decl] : config.arbiters) {
    const std::string key = "arbiters." + id;
    LoadedPlugin info{id, decl.type, {}, decl.parameters, {}};
    std::shared_ptr<plugin::Arbiter> arbiter;
    try {
      info.file = reg->loader_->find(decl.type);
      arbiter = reg->loader_->createArbiterFromFile(info.file);
    } catch (const Error& e) {
      errors.push_back(key + ".plugin: " + e.what());
      continue;
    }
    if (auto st = arbiter->configure(decl.parameters); !st.ok()) {
      errors.push_back(key + ": " + st.message);
      continue;
    }
    info.descriptions = arbiter->describeParameters();
    arbiters[id] = std::move(arbiter);
    reg->arbiters_.push_back(std::move(info));
  }

  for (const auto& [name, p] : config.profiles) {
    const auto space = spaces.find({p.search_space, p.robot});
    const auto arbiter = arbiters.find(p.arbiter);
    if (space == spaces.end() || arbiter == arbiters.end()) continue;  // already reported
    reg->profiles_[name] = {name,          p.search_space, config.search_spaces.at(p.search_space).type,
                            p.arbiter,     p.robot,        config.robots.at(p.robot),
                            space->second, arbiter->second};
  }
  return reg;
}

const ResolvedProfile* Registry::profile(const std::string& name) const {
  const auto it = profiles_.find(name);
  return it == profiles_.end() ? nullptr : &it->second;
}

}  // namespace tseasl::host
