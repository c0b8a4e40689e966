#include "tseasl/host/config.hpp"

#include <set>

namespace tseasl::host {
namespace fs = std::filesystem;

bool toParameterValue(const YAML::Node& node, plugin::ParameterValue& value) {
  if (node.IsSequence()) {
    std::vector<double> list;
    for (const auto& item : node) {
      double d = 0.0;
      if (!item.IsScalar() || !YAML::convert<double>::decode(item, d)) return false;
      list.push_back(d);
    }
    value = list;
    return true;
  }
  if (!node.IsScalar()) return false;
  // An unquoted scalar is typed by yaml-cpp's own conversions (YAML 1.1: true/True/TRUE, yes, on
  // are booleans; integers before other numbers); a quoted one is always a string.
  if (node.Tag() != "!") {
    if (bool b = false; YAML::convert<bool>::decode(node, b)) {
      value = b;
      return true;
    }
    if (long long i = 0; YAML::convert<long long>::decode(node, i)) {
      value = static_cast<std::int64_t>(i);
      return true;
    }
    if (double d = 0.0; YAML::convert<double>::decode(node, d)) {
      value = d;
      return true;
    }
  }
  value = node.Scalar();
  return true;
}

namespace {

void checkKeys(const YAML::Node& node, const std::set<std::string>& known, const std::string& path,
               std::vector<std::string>& errors) {
  for (const auto& kv : node) {
    const auto key = kv.first.as<std::string>();
    if (!known.contains(key)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      errors.push_back(path + (path.empty() ? "" : ".") + key + ": unknown key (known: " + list + ")");
    }
  }
}

bool readDouble(const YAML::Node& node, const std::string& path, double& out,
                std::vector<std::string>& errors) {
  if (!node) return false;
  double d = 0.0;
  if (!node.IsScalar() || !YAML::convert<double>::decode(node, d)) {
    errors.push_back(path + ": must be a number");
    return false;
  }
  out = d;
  return true;
}

bool readBool(const YAML::Node& node, const std::string& path, bool& out, std::vector<std::string>& errors) {
  if (!node) return false;
  bool b = false;
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, b)) {
    errors.push_back(path + ": must be true or false");
    return false;
  }
  out = b;
  return true;
}

std::map<std::string, PluginDeclaration> parsePlugins(const YAML::Node& node, const std::string& section,
                                                      std::vector<std::string>& errors) {
  std::map<std::string, PluginDeclaration> out;
  if (!node) return out;
  if (!node.IsMap()) {
    errors.push_back(section + ": must be a mapping of id -> {plugin: type, ...}");
    return out;
  }
  for (const auto& kv : node) {
    PluginDeclaration decl;
    decl.id = kv.first.as<std::string>();
    const std::string path = section + "." + decl.id;
    if (!kv.second.IsMap()) {
      errors.push_back(path + ": must be a mapping with a 'plugin' key");
      continue;
    }
    for (const auto& p : kv.second) {
      const auto key = p.first.as<std::string>();
      if (key == "plugin") {
        if (!p.second.IsScalar()) {
          errors.push_back(path + ".plugin: must be a plugin type name");
        } else {
          decl.type = p.second.Scalar();
        }
        continue;
      }
      plugin::ParameterValue v;
      if (!toParameterValue(p.second, v)) {
        errors.push_back(path + "." + key + ": must be a scalar or a list of numbers");
        continue;
      }
      decl.parameters[key] = v;
    }
    if (decl.type.empty()) errors.push_back(path + ": missing 'plugin' (the plugin type)");
    out[decl.id] = decl;
  }
  return out;
}

}  // namespace

RobotModel parseRobot(const YAML::Node& node, const std::string& path, std::vector<std::string>& errors) {
  RobotModel robot = RobotModel::warthog();
  if (!node.IsMap()) {
    errors.push_back(path + ": must be a mapping of robot parameters");
    return robot;
  }
  checkKeys(node,
            {"footprint", "max_speed", "max_accel", "max_decel", "max_lateral_accel", "min_turning_radius",
             "max_yaw_rate", "min_terrain_speed", "footprint_padding", "turn_in_place", "max_yaw_accel",
             "reverse", "terrain"},
            path, errors);
  if (const auto fp = node["footprint"]) {
    std::vector<Vec2> points;
    bool ok = fp.IsSequence();
    for (const auto& pt : fp) {
      double x = 0.0;
      double y = 0.0;
      if (!pt.IsSequence() || pt.size() != 2 || !YAML::convert<double>::decode(pt[0], x) ||
          !YAML::convert<double>::decode(pt[1], y)) {
        ok = false;
        break;
      }
      points.emplace_back(x, y);
    }
    if (!ok) {
      errors.push_back(path + ".footprint: must be a list of [x, y] points");
    } else {
      robot.footprint = points;
    }
  }
  readDouble(node["max_speed"], path + ".max_speed", robot.max_speed, errors);
  readDouble(node["max_accel"], path + ".max_accel", robot.max_accel, errors);
  readDouble(node["max_decel"], path + ".max_decel", robot.max_decel, errors);
  readDouble(node["max_lateral_accel"], path + ".max_lateral_accel", robot.max_lateral_accel, errors);
  readDouble(node["min_turning_radius"], path + ".min_turning_radius", robot.min_turning_radius, errors);
  readDouble(node["max_yaw_rate"], path + ".max_yaw_rate", robot.max_yaw_rate, errors);
  readDouble(node["min_terrain_speed"], path + ".min_terrain_speed", robot.min_terrain_speed, errors);
  readBool(node["turn_in_place"], path + ".turn_in_place", robot.turn_in_place, errors);
  readDouble(node["max_yaw_accel"], path + ".max_yaw_accel", robot.max_yaw_accel, errors);
  if (const auto reverse = node["reverse"]) {
    if (!reverse.IsMap()) {
      errors.push_back(path + ".reverse: must be a mapping {enabled, max_speed, cost_factor}");
    } else {
      checkKeys(reverse, {"enabled", "max_speed", "cost_factor"}, path + ".reverse", errors);
      readBool(reverse["enabled"], path + ".reverse.enabled", robot.reverse.enabled, errors);
      readDouble(reverse["max_speed"], path + ".reverse.max_speed", robot.reverse.max_speed, errors);
      readDouble(reverse["cost_factor"], path + ".reverse.cost_factor", robot.reverse.cost_factor, errors);
    }
  }
  if (const auto terrain = node["terrain"]) {
    const std::string where = path + ".terrain";
    if (!terrain.IsMap()) {
      errors.push_back(where +
                       ": must be a mapping {wheelbase, track, max_roll_deg, max_pitch_deg, traction, "
                       "speed_knee, min_speed}");
    } else {
      checkKeys(
          terrain,
          {"wheelbase", "track", "max_roll_deg", "max_pitch_deg", "traction", "speed_knee", "min_speed"},
          where, errors);
      auto& t = robot.terrain;
      readDouble(terrain["wheelbase"], where + ".wheelbase", t.wheelbase, errors);
      readDouble(terrain["track"], where + ".track", t.track, errors);
      double roll_deg = toDegrees(t.max_roll);
      double pitch_deg = toDegrees(t.max_pitch);
      readDouble(terrain["max_roll_deg"], where + ".max_roll_deg", roll_deg, errors);
      readDouble(terrain["max_pitch_deg"], where + ".max_pitch_deg", pitch_deg, errors);
      t.max_roll = fromDegrees(roll_deg);
      t.max_pitch = fromDegrees(pitch_deg);
      readDouble(terrain["traction"], where + ".traction", t.traction, errors);
      readDouble(terrain["speed_knee"], where + ".speed_knee", t.speed_knee, errors);
      readDouble(terrain["min_speed"], where + ".min_speed", t.min_speed, errors);
    }
  }
  double padding = 0.0;
  readDouble(node["footprint_padding"], path + ".footprint_padding", padding, errors);
  if (!(padding >= 0.0 && padding <= 1.0)) {
    errors.push_back(path + ".footprint_padding: must be between 0 and 1 m, got " + std::to_string(padding));
  } else if (auto problem = robot.validate(); !problem.empty()) {
    errors.push_back(path + ": " + problem);
  } else {
    robot.padFootprint(padding);  // the body is valid; every check uses it padded
  }
  return robot;
}

namespace {
/// parseConfig without its guard against yaml-cpp's exceptions.
Config parseConfigUnguarded(const YAML::Node& root, const fs::path& base_dir,
                            std::vector<std::string>& errors) {
  Config cfg;
  if (!root || root.IsNull()) {
    errors.push_back("configuration is empty");
    return cfg;
  }
  if (!root.IsMap()) {
    errors.push_back("configuration must be a YAML mapping");
    return cfg;
  }
  checkKeys(root, {"plugin_dirs", "robots", "search_spaces", "arbiters", "profiles", "server"}, "", errors);
  auto addDirs = [&](const YAML::Node& dirs, const std::string& path) {
    if (!dirs) return;
    if (!dirs.IsSequence()) {
      errors.push_back(path + ": must be a list of directories");
      return;
    }
    for (const auto& d : dirs) {
      fs::path p = d.as<std::string>();
      cfg.plugin_dirs.push_back(p.is_absolute() ? p : base_dir / p);
    }
  };
  addDirs(root["plugin_dirs"], "plugin_dirs");
  if (root["server"]) {
    cfg.server = root["server"];
    if (cfg.server.IsMap()) addDirs(cfg.server["plugin_dirs"], "server.plugin_dirs");
  }
  if (const auto robots = root["robots"]) {
    if (!robots.IsMap()) {
      errors.push_back("robots: must be a mapping of id -> robot model");
    } else {
      for (const auto& kv : robots) {
        const auto id = kv.first.as<std::string>();
        cfg.robots[id] = parseRobot(kv.second, "robots." + id, errors);
        cfg.robots[id].name = id;
      }
    }
  }
  cfg.search_spaces = parsePlugins(root["search_spaces"], "search_spaces", errors);
  cfg.arbiters = parsePlugins(root["arbiters"], "arbiters", errors);
  if (const auto profiles = root["profiles"]) {
    if (!profiles.IsMap()) {
      errors.push_back("profiles: must be a mapping of id -> {search_space, arbiter, robot}");
    } else {
      for (const auto& kv : profiles) {
        ProfileDeclaration p;
        p.id = kv.first.as<std::string>();
        const std::string path = "profiles." + p.id;
        if (!kv.second.IsMap()) {
          errors.push_back(path + ": must be a mapping");
          continue;
        }
        checkKeys(kv.second, {"search_space", "arbiter", "robot"}, path, errors);
        auto ref = [&](const char* key, const auto& known, std::string& out) {
          const auto node = kv.second[key];
          if (!node || !node.IsScalar()) {
            errors.push_back(path + "." + key + ": missing");
            return;
          }
          out = node.Scalar();
          if (!known.contains(out)) {
            std::string list;
            for (const auto& [k, v] : known) list += (list.empty() ? "" : ", ") + k;
            errors.push_back(path + "." + key + ": unknown id '" + out +
                             "' (known: " + (list.empty() ? std::string("none") : list) + ")");
          }
        };
        ref("search_space", cfg.search_spaces, p.search_space);
        ref("arbiter", cfg.arbiters, p.arbiter);
        ref("robot", cfg.robots, p.robot);
        cfg.profiles[p.id] = p;
      }
    }
  }
  return cfg;
}

}  // namespace

Config parseConfig(const YAML::Node& root, const fs::path& base_dir, std::vector<std::string>& errors) {
  // A node of the wrong kind where a name or value is read (a mapping as a key, a list as a
  // directory) makes yaml-cpp throw; it is an error in the file like the others, with its place.
  try {
    return parseConfigUnguarded(root, base_dir, errors);
  } catch (const YAML::Exception& e) {
    errors.push_back(std::string("configuration: ") + e.what());
    return {};
  }
}

Config loadConfigFile(const fs::path& file, std::vector<std::string>& errors) {
  std::error_code ec;
  if (!fs::exists(file, ec)) {
    errors.push_back(file.string() + ": no such file");
    return {};
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    errors.push_back(file.string() + ": malformed YAML: " + e.what());
    return {};
  }
  Config cfg = parseConfig(root, fs::absolute(file).parent_path(), errors);
  cfg.source = file;
  return cfg;
}

}  // namespace tseasl::host
