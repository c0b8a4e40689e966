#pragma once
// The `server:` section of the configuration.

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <string>
#include <vector>

namespace tseasl::server {

struct ServerOptions {
  std::string listen = "127.0.0.1:50051";  ///< host:port; port 0 picks a free one
  std::string metrics_listen;              ///< host:port of the Prometheus /metrics page; "" = off
  int planning_threads = 2;                ///< worker pool running the planning cycles
  int max_sessions = 64;
  std::size_t max_map_cells = 4'000'000;     ///< 2000 x 2000
  int max_message_bytes = 64 * 1024 * 1024;  ///< gRPC receive limit
  double drain_timeout_s = 5.0;              ///< SIGTERM: how long running cycles may finish
  double deadline_grace_ms = 250.0;          ///< a cycle this much over its deadline fails
  int max_queued_plans = 8;                  ///< Plan calls waiting for a worker; more: RESOURCE_EXHAUSTED
  double plan_queue_timeout_ms = 2000.0;     ///< a Plan call that waited this long is not run
  std::string log_level = "info";
};

/// Parses the section; problems are appended to `errors` as "server.key: what is wrong".
[[nodiscard]] ServerOptions parseServerOptions(const YAML::Node& node, std::vector<std::string>& errors);

}  // namespace tseasl::server
