#pragma once
// The `server:` section of the configuration.

#include "limits.hpp"

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <string>
#include <vector>

namespace tseasl::server {

/// `server.tls`: TLS on the listening port. The files are watched and reloaded when they change
/// (gRPC's file-watcher provider, every `reload_interval_s`), so certificates rotate without a
/// restart.
struct TlsOptions {
  std::string cert_file;             ///< PEM certificate chain of the server
  std::string key_file;              ///< PEM private key
  std::string client_ca_file;        ///< PEM CA bundle that client certificates must chain to
  std::string client_auth = "none";  ///< none | request (verify if sent) | require
  int reload_interval_s = 10;
  [[nodiscard]] bool enabled() const { return !cert_file.empty(); }
};

struct ServerOptions {
  std::string listen = "127.0.0.1:50051";  ///< host:port; port 0 picks a free one
  std::string metrics_listen;              ///< host:port of the Prometheus /metrics page; "" = off
  int planning_threads = 2;                ///< worker pool running the planning cycles
  int max_sessions = 64;
  std::size_t max_map_cells = 4'000'000;     ///< 2000 x 2000
  int max_message_bytes = 64 * 1024 * 1024;  ///< gRPC receive limit
  double drain_timeout_s = 5.0;              ///< SIGTERM: how long running cycles may finish
  double deadline_grace_ms = 250.0;          ///< a cycle this much over its deadline fails
  /// A queued cycle needs a thread this long before its deadline: once one has waited past that,
  /// the running cycles whose searches have a solution end with it. 0: never.
  double yield_margin_ms = 60.0;
  int max_queued_plans = 8;               ///< Plan calls waiting for a worker; more: RESOURCE_EXHAUSTED
  double plan_queue_timeout_ms = 2000.0;  ///< a Plan call that waited this long is not run
  std::string log_level = "info";
  /// The name HelloAck.server_id gives this replica; "" = the host's name and the bound port.
  std::string replica_id;
  TlsOptions tls;
  bool allow_insecure = false;  ///< plaintext on a non-loopback address (warned about)
  std::string tokens_file;      ///< server.auth.tokens_file; "" = authentication off
  LimitOptions limits;          ///< server.limits
};

/// The TLS section's consistency (key with certificate, client_auth and its CA); problems are
/// appended to `errors` as "server.tls...: what is wrong".
void checkTlsOptions(const TlsOptions& tls, std::vector<std::string>& errors);

/// True when `listen` (host:port) binds only the loopback interface.
[[nodiscard]] bool isLoopbackAddress(const std::string& listen);

/// Parses the section; problems are appended to `errors` as "server.key: what is wrong".
[[nodiscard]] ServerOptions parseServerOptions(const YAML::Node& node, std::vector<std::string>& errors);

}  // namespace tseasl::server
