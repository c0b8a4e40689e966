#include "server_options.hpp"

#include <set>

namespace tseasl::server {

namespace {

template <class T>
void read(const YAML::Node& node, const char* key, T& value, std::vector<std::string>& errors, double min,
          double max, const std::string& section = "server") {
  const YAML::Node v = node[key];
  if (!v) return;
  const std::string path = section + "." + key;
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

void readString(const YAML::Node& node, const char* key, std::string& value, std::vector<std::string>& errors,
                const std::string& section = "server") {
  const YAML::Node v = node[key];
  if (!v) return;
  if (!v.IsScalar()) {
    errors.push_back(section + "." + key + ": must be a string");
    return;
  }
  value = v.as<std::string>();
}

void readBool(const YAML::Node& node, const char* key, bool& value, std::vector<std::string>& errors) {
  const YAML::Node v = node[key];
  if (!v) return;
  try {
    value = v.as<bool>();
  } catch (const YAML::Exception&) {
    errors.push_back(std::string("server.") + key + ": must be true or false");
  }
}

/// Unknown keys of a section are errors naming the known ones.
void checkKeys(const YAML::Node& node, const std::string& section, const std::set<std::string>& known,
               std::vector<std::string>& errors) {
  for (const auto& kv : node) {
    const auto key = kv.first.as<std::string>();
    if (known.contains(key)) continue;
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
    errors.push_back(section + "." + key + ": unknown key (known: " + list + ")");
  }
}

/// A nested section: null or absent is empty; anything but a mapping is an error.
bool section(const YAML::Node& node, const std::string& name, std::vector<std::string>& errors) {
  if (!node || node.IsNull()) return false;
  if (!node.IsMap()) {
    errors.push_back(name + ": must be a mapping");
    return false;
  }
  return true;
}

void parseTls(const YAML::Node& node, TlsOptions& tls, std::vector<std::string>& errors) {
  const std::string at = "server.tls";
  if (!section(node, at, errors)) return;
  checkKeys(node, at, {"cert_file", "key_file", "client_ca_file", "client_auth", "reload_interval_s"},
            errors);
  readString(node, "cert_file", tls.cert_file, errors, at);
  readString(node, "key_file", tls.key_file, errors, at);
  readString(node, "client_ca_file", tls.client_ca_file, errors, at);
  readString(node, "client_auth", tls.client_auth, errors, at);
  read(node, "reload_interval_s", tls.reload_interval_s, errors, 1, 86400, at);
  checkTlsOptions(tls, errors);
}

}  // namespace

void checkTlsOptions(const TlsOptions& tls, std::vector<std::string>& errors) {
  const std::string at = "server.tls";
  if (tls.cert_file.empty() != tls.key_file.empty()) {
    errors.push_back(at + ": cert_file and key_file go together");
  }
  if (tls.client_auth != "none" && tls.client_auth != "request" && tls.client_auth != "require") {
    errors.push_back(at + ".client_auth: '" + tls.client_auth + "' is not one of none, request, require");
  } else if (tls.client_auth != "none" && tls.client_ca_file.empty()) {
    errors.push_back(at + ".client_auth: " + tls.client_auth +
                     " needs client_ca_file to verify certificates");
  }
  if (!tls.enabled() && !tls.client_ca_file.empty()) {
    errors.push_back(at + ": client_ca_file without cert_file and key_file");
  }
}

namespace {
ServerOptions parseServerOptionsUnguarded(const YAML::Node& node, std::vector<std::string>& errors) {
  ServerOptions o;
  if (!node || node.IsNull()) return o;
  if (!node.IsMap()) {
    errors.push_back("server: must be a mapping");
    return o;
  }
  checkKeys(
      node, "server",
      {"listen", "metrics_listen", "planning_threads", "max_sessions", "max_map_cells", "max_message_bytes",
       "drain_timeout_s", "deadline_grace_ms", "yield_margin_ms", "log_level", "plugin_dirs",
       "max_queued_plans", "plan_queue_timeout_ms", "tls", "allow_insecure", "auth", "limits", "replica_id"},
      errors);
  parseTls(node["tls"], o.tls, errors);
  readBool(node, "allow_insecure", o.allow_insecure, errors);
  if (section(node["auth"], "server.auth", errors)) {
    checkKeys(node["auth"], "server.auth", {"tokens_file"}, errors);
    readString(node["auth"], "tokens_file", o.tokens_file, errors, "server.auth");
  }
  if (section(node["limits"], "server.limits", errors)) {
    const YAML::Node limits = node["limits"];
    checkKeys(limits, "server.limits", {"messages_per_s", "bytes_per_s", "streams"}, errors);
    read(limits, "messages_per_s", o.limits.messages_per_s, errors, 0, 1e7, "server.limits");
    read(limits, "bytes_per_s", o.limits.bytes_per_s, errors, 0, 1e12, "server.limits");
    read(limits, "streams", o.limits.streams, errors, 0, 100000, "server.limits");
  }
  readString(node, "listen", o.listen, errors);
  readString(node, "metrics_listen", o.metrics_listen, errors);
  read(node, "planning_threads", o.planning_threads, errors, 1, 256);
  read(node, "max_sessions", o.max_sessions, errors, 1, 100000);
  read(node, "max_map_cells", o.max_map_cells, errors, 1, 1e9);
  read(node, "max_message_bytes", o.max_message_bytes, errors, 1024, 1 << 30);
  read(node, "drain_timeout_s", o.drain_timeout_s, errors, 0, 3600);
  read(node, "deadline_grace_ms", o.deadline_grace_ms, errors, 0, 60000);
  read(node, "yield_margin_ms", o.yield_margin_ms, errors, 0, 60000);
  read(node, "max_queued_plans", o.max_queued_plans, errors, 1, 10000);
  read(node, "plan_queue_timeout_ms", o.plan_queue_timeout_ms, errors, 1, 3.6e6);
  readString(node, "log_level", o.log_level, errors);
  readString(node, "replica_id", o.replica_id, errors);
  if (o.replica_id.size() > 128) errors.push_back("server.replica_id: at most 128 characters");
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

bool isLoopbackAddress(const std::string& listen) {
  if (listen.rfind("unix:", 0) == 0) return true;
  const auto colon = listen.rfind(':');
  std::string host = colon == std::string::npos ? listen : listen.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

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
