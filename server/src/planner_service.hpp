#pragma once
// The tseasl.v1.Planner service on gRPC's callback API: one NavigateStream per robot stream,
// the one-shot Plan and ListProfiles. Planning runs on the worker pool, never on gRPC's threads.

#include "auth.hpp"
#include "limits.hpp"
#include "metrics.hpp"
#include "server_options.hpp"
#include "worker_pool.hpp"

#include "tseasl/core/stop_condition.hpp"
#include "tseasl/host/registry.hpp"
#include "tseasl/v1/planning.grpc.pb.h"

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>

namespace tseasl::server {

class NavigateStream;

/// How a draining server ends its streams and refuses new ones: UNAVAILABLE with a message that
/// starts with "move:", so that a client resumes on another replica at once (no backoff).
[[nodiscard]] grpc::Status drainStatus();

/// A peer ("ipv4:10.0.0.7:40312") without its port: the limits' key when authentication is off.
[[nodiscard]] std::string peerHost(const std::string& peer);

class PlannerService final : public v1::Planner::CallbackService {
 public:
  PlannerService(std::shared_ptr<const host::Registry> registry, ServerOptions options, Metrics& metrics,
                 WorkerPool& pool);
  ~PlannerService() override;

  grpc::ServerBidiReactor<v1::ClientMessage, v1::ServerMessage>* Navigate(
      grpc::CallbackServerContext* context) override;
  grpc::ServerUnaryReactor* Plan(grpc::CallbackServerContext* context, const v1::PlanRequest* request,
                                 v1::PlanResponse* response) override;
  grpc::ServerUnaryReactor* ListProfiles(grpc::CallbackServerContext* context,
                                         const v1::ListProfilesRequest* request,
                                         v1::ListProfilesResponse* response) override;

  /// New sessions and Plan calls are refused with UNAVAILABLE; open streams end after their
  /// running cycle; running Plan calls finish (or stop when the shutdown cancels them).
  void beginDrain();

  // For NavigateStream.
  struct Claim {
    grpc::Status status;                       ///< not OK: refuse the hello with it
    std::shared_ptr<NavigateStream> replaced;  ///< the older stream of the same robot id
  };
  /// Registers `stream` as robot_id's. An older stream of the same id is replaced only when it has
  /// the same identity (PERMISSION_DENIED otherwise).
  Claim claimRobot(const std::string& robot_id, const std::shared_ptr<NavigateStream>& stream);
  void streamDone(NavigateStream* stream, const std::string& robot_id);
  [[nodiscard]] const host::Registry& registry() const { return *registry_; }
  [[nodiscard]] const ServerOptions& options() const { return options_; }
  [[nodiscard]] Metrics& metrics() { return metrics_; }
  [[nodiscard]] WorkerPool& pool() { return pool_; }
  [[nodiscard]] std::uint64_t nextSessionId();
  /// server.replica_id, or host:port once the server has bound its port (HelloAck.server_id).
  [[nodiscard]] std::string replicaId() const;
  void setReplicaId(std::string id);
  [[nodiscard]] Authenticator& authenticator() { return auth_; }
  [[nodiscard]] IdentityLimiter& limiter() { return limiter_; }
  /// Authenticates the caller of `context` for `method`; a refusal is counted and audited.
  grpc::Status authenticateCall(const grpc::ServerContextBase& context, Method method, Caller& caller);
  /// Authorizes `caller` for `method` (Navigate: under robot_id); audited either way.
  grpc::Status authorizeCall(const Caller& caller, Method method, const std::string& robot_id = {});
  /// A limit's refusal: counted, logged, and the RESOURCE_EXHAUSTED status to answer.
  grpc::Status limitRefused(const LimitRefusal& refusal);

 private:
  /// A Plan call on a worker: refused if it waited too long or was cancelled meanwhile; planned
  /// under its deadline, stopping when it is cancelled; answered through `call`.
  void runPlan(grpc::ServerUnaryReactor& call, const std::atomic<bool>& cancelled,
               const v1::PlanRequest& request, v1::PlanResponse& response,
               std::chrono::system_clock::time_point rpc_deadline, SteadyClock::time_point queued_at);

  std::shared_ptr<const host::Registry> registry_;
  ServerOptions options_;
  Metrics& metrics_;
  WorkerPool& pool_;
  mutable std::mutex mutex_;
  bool draining_ = false;
  std::uint64_t session_counter_ = 0;
  std::string replica_id_;
  std::map<NavigateStream*, std::weak_ptr<NavigateStream>> streams_;
  std::map<std::string, std::weak_ptr<NavigateStream>> by_robot_;
  Authenticator auth_;
  IdentityLimiter limiter_;
};

}  // namespace tseasl::server
