#pragma once
// The planning server: the registry of configured plugins, the worker pool, the metrics, and the
// gRPC server with the Planner service, the health service and server reflection.

#include "metrics.hpp"
#include "planner_service.hpp"
#include "server_options.hpp"
#include "worker_pool.hpp"

#include <grpcpp/grpcpp.h>

#include <memory>

namespace tseasl::server {

class Server {
 public:
  /// Binds and starts serving; throws tseasl::Error when the address cannot be bound.
  Server(std::shared_ptr<const host::Registry> registry, const ServerOptions& options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  [[nodiscard]] int port() const { return port_; }
  [[nodiscard]] std::string metricsPort() const { return metrics_->boundAddress(); }
  /// Health NOT_SERVING, refuse new sessions, end open streams after their running cycle, then
  /// shut down, cancelling whatever is still running at `options.drain_timeout_s`.
  void drain();
  /// SIGHUP: re-reads the tokens file (keeping the old identities when it is broken).
  void reload();
  /// Blocks until the server has shut down.
  void wait();

 private:
  ServerOptions options_;
  std::unique_ptr<Metrics> metrics_;
  std::unique_ptr<WorkerPool> pool_;
  std::unique_ptr<PlannerService> service_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
};

}  // namespace tseasl::server
