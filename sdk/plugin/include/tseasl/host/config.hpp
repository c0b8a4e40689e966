#pragma once
// The YAML configuration shared by the server and the CLI, Nav2-style: plugins declared by id
// with their `plugin:` type and own parameters, robot models, and profiles combining a search
// space, an arbiter and a robot. Every problem is collected with the key path that causes it.
//
//   plugin_dirs: [...]            (optional; relative to the file; server.plugin_dirs also works)
//   robots:        {<id>: {footprint: [[x, y], ...], max_speed: 2.0, ...}}
//   search_spaces: {<id>: {plugin: <type>, <param>: <value>, ...}}
//   arbiters:      {<id>: {plugin: <type>, <param>: <value>, ...}}
//   profiles:      {<id>: {search_space: <id>, arbiter: <id>, robot: <id>}}
//   server:        {...}          (read by the server only)

#include "tseasl/core/robot_model.hpp"
#include "tseasl/plugin/parameters.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace tseasl::host {

struct PluginDeclaration {
  std::string id;
  std::string type;  ///< the `plugin:` value
  plugin::ParameterMap parameters;
};

struct ProfileDeclaration {
  std::string id;
  std::string search_space;
  std::string arbiter;
  std::string robot;
};

struct Config {
  std::filesystem::path source;  ///< the file it was read from (empty for strings)
  std::vector<std::filesystem::path> plugin_dirs;
  std::map<std::string, RobotModel> robots;
  std::map<std::string, PluginDeclaration> search_spaces;
  std::map<std::string, PluginDeclaration> arbiters;
  std::map<std::string, ProfileDeclaration> profiles;
  YAML::Node server;  ///< the `server:` section, validated by the server
};

/// Parses a configuration document. Problems (unknown keys, wrong types, out-of-range robot
/// limits, profiles naming unknown ids) are appended to `errors` as "key.path: what is wrong";
/// the returned Config holds whatever parsed. `base_dir` resolves relative plugin directories.
[[nodiscard]] Config parseConfig(const YAML::Node& root, const std::filesystem::path& base_dir,
                                 std::vector<std::string>& errors);
/// Reads and parses a file; a missing file or malformed YAML is an error in `errors`.
[[nodiscard]] Config loadConfigFile(const std::filesystem::path& file, std::vector<std::string>& errors);

/// Converts a YAML scalar or sequence of numbers to a parameter value; false if it cannot.
bool toParameterValue(const YAML::Node& node, plugin::ParameterValue& value);
/// A robot model from YAML, starting from the Warthog's values for anything not given.
[[nodiscard]] RobotModel parseRobot(const YAML::Node& node, const std::string& path,
                                    std::vector<std::string>& errors);

}  // namespace tseasl::host
