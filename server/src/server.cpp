#include "server.hpp"

#include "tseasl/core/error.hpp"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <thread>

namespace tseasl::server {

Server::Server(std::shared_ptr<const host::Registry> registry, const ServerOptions& options)
    : options_(options) {
  try {
    metrics_ = std::make_unique<Metrics>(options.metrics_listen);
  } catch (const std::exception& e) {
    throw Error("server.metrics_listen: cannot serve metrics on '" + options.metrics_listen +
                "': " + e.what());
  }
  pool_ = std::make_unique<WorkerPool>(options.planning_threads,
                                       static_cast<std::size_t>(options.max_queued_plans),
                                       [metrics = metrics_.get()](const std::string& what) {
                                         metrics->taskFailed();
                                         spdlog::error("a task on the worker pool failed: {}", what);
                                       });
  service_ = std::make_unique<PlannerService>(std::move(registry), options, *metrics_, *pool_);

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  builder.AddListeningPort(options.listen, grpc::InsecureServerCredentials(), &port_);
  builder.SetMaxReceiveMessageSize(options.max_message_bytes);
  builder.SetMaxSendMessageSize(options.max_message_bytes);
  builder.RegisterService(service_.get());
  server_ = builder.BuildAndStart();
  if (!server_ || port_ == 0) throw Error("server.listen: cannot listen on '" + options.listen + "'");
  server_->GetHealthCheckService()->SetServingStatus(true);
  spdlog::info("serving tseasl.v1.Planner on port {} ({} planning threads{})", port_,
               options.planning_threads,
               options.metrics_listen.empty() ? "" : ", metrics on port " + metrics_->boundAddress());
}

Server::~Server() {
  if (server_) {
    server_->Shutdown(std::chrono::system_clock::now());
    server_->Wait();
  }
  pool_.reset();  // finishes queued cycles; their streams are gone and drop the results
}

void Server::drain() {
  spdlog::info("draining (up to {} s)", options_.drain_timeout_s);
  server_->GetHealthCheckService()->SetServingStatus(false);
  service_->beginDrain();
  const auto deadline =
      std::chrono::system_clock::now() + std::chrono::duration_cast<std::chrono::system_clock::duration>(
                                             std::chrono::duration<double>(options_.drain_timeout_s));
  // Shutdown stops new calls at once and cancels what is still open at the deadline.
  server_->Shutdown(deadline);
}

void Server::wait() {
  server_->Wait();
}

}  // namespace tseasl::server
