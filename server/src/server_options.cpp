#include "server_options.hpp"

#include <set>

namespace tseasl::server {

namespace {

template <class T>
void read(const YAML::Node& node, const char* key, T& value, std::vector<std::string>& errors, double min,
          double max) {
  const YAML::Node v = node[key];
  if (!v) return;
  const std::string path = std::string("server.") + key;
  try {
    const T parsed = v.as<T>();
    if (static_cast<double>(parsed) < min || static_cast<double>(parsed) > max) {
      errors.push_back(path + ": " + std::to_string(parsed) + " is outside [" + std::to_string(min) + ", " +
                       std::to_string(max) + "]");
      return;
    }
    value = parsed;
  } catch (const YAML::Exception&) {
    errors.push_back(path + ": must be a number");
  }
}

void readString(const YAML::Node& node, const char* key, std::string& value,
                std::vector<std::string>& errors) {
  const YAML::Node v = node[key];
  if (!v) return;
  if (!v.IsScalar()) {
    errors.push_back(std::string("server.") + key + ": must be a string");
    return;
  }
  value = v.as<std::string>();
}

}  // namespace

namespace {
ServerOptions parseServerOptionsUnguarded(const YAML::Node& node, std::vector<std::string>& errors) {
  ServerOptions o;
  if (!node || node.IsNull()) return o;
  if (!node.IsMap()) {
    errors.push_back("server: must be a mapping");
    return o;
  }
  static const std::set<std::string> known = {
      "listen",        "metrics_listen",    "planning_threads", "max_sessions",
      "max_map_cells", "max_message_bytes", "drain_timeout_s",  "deadline_grace_ms",
      "log_level",     "plugin_dirs",       "max_queued_plans", "plan_queue_timeout_ms"};
  for (const auto& kv : node) {
    const auto key = kv.first.as<std::string>();
    if (!known.contains(key)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      errors.push_back("server." + key + ": unknown key (known: " + list + ")");
    }
  }
  readString(node, "listen", o.listen, errors);
  readString(node, "metrics_listen", o.metrics_listen, errors);
  read(node, "planning_threads", o.planning_threads, errors, 1, 256);
  read(node, "max_sessions", o.max_sessions, errors, 1, 100000);
  read(node, "max_map_cells", o.max_map_cells, errors, 1, 1e9);
  read(node, "max_message_bytes", o.max_message_bytes, errors, 1024, 1 << 30);
  read(node, "drain_timeout_s", o.drain_timeout_s, errors, 0, 3600);
  read(node, "deadline_grace_ms", o.deadline_grace_ms, errors, 0, 60000);
  read(node, "max_queued_plans", o.max_queued_plans, errors, 1, 10000);
  read(node, "plan_queue_timeout_ms", o.plan_queue_timeout_ms, errors, 1, 3.6e6);
  readString(node, "log_level", o.log_level, errors);
  static const std::set<std::string> levels = {"trace", "debug", "info", "warn", "error", "off"};
  if (!levels.contains(o.log_level)) {
    errors.push_back("server.log_level: '" + o.log_level +
                     "' is not one of trace, debug, info, warn, error, off");
  }
  if (o.listen.find(':') == std::string::npos)
    errors.push_back("server.listen: '" + o.listen + "' is not host:port");
  if (!o.metrics_listen.empty() && o.metrics_listen.find(':') == std::string::npos) {
    errors.push_back("server.metrics_listen: '" + o.metrics_listen + "' is not host:port");
  }
  return o;
}
}  // namespace

ServerOptions parseServerOptions(const YAML::Node& node, std::vector<std::string>& errors) {
  // A mapping where a key or a string is read makes yaml-cpp throw: an error like the others.
  try {
    return parseServerOptionsUnguarded(node, errors);
  } catch (const YAML::Exception& e) {
    errors.push_back(std::string("server: ") + e.what());
    return {};
  }
}

}  // namespace tseasl::server
