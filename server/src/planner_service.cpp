#include "planner_service.hpp"

#include "navigate_stream.hpp"

#include "tseasl/api/convert.hpp"
#include "tseasl/api/plugin_convert.hpp"
#include "tseasl/core/error.hpp"
#include "tseasl/plugin/export.hpp"

#include <spdlog/spdlog.h>

#include <atomic>
#include <cmath>
#include <sstream>

namespace tseasl::server {

std::string peerHost(const std::string& peer) {
  // "ipv4:10.0.0.7:40312", "ipv6:[::1]:40312", "unix:/run/x": the address without its port.
  const auto colon = peer.rfind(':');
  if (peer.rfind("unix:", 0) == 0 || colon == std::string::npos || colon <= peer.find(':')) return peer;
  return peer.substr(0, colon);
}

namespace {

void describe(const host::LoadedPlugin& p, const char* kind, v1::PluginInstance& out) {
  out.set_id(p.id);
  out.set_kind(kind);
  out.set_plugin(p.type);
  out.set_file(p.file.string());
  for (const auto& d : p.descriptions) {
    auto* m = out.add_parameters();
    m->set_name(d.name);
    m->set_type(plugin::toString(d.type));
    m->set_default_value(plugin::toString(d.default_value));
    const auto it = p.parameters.find(d.name);
    m->set_value(plugin::toString(it == p.parameters.end() ? d.default_value : it->second));
    m->set_description(d.description);
    std::ostringstream range;
    if (!d.choices.empty()) {
      for (std::size_t i = 0; i < d.choices.size(); ++i) range << (i ? ", " : "") << d.choices[i];
    } else if (d.min || d.max) {
      range << "[" << (d.min ? std::to_string(*d.min) : "-inf") << ", "
            << (d.max ? std::to_string(*d.max) : "inf") << "]";
    }
    m->set_range(range.str());
  }
}

}  // namespace

PlannerService::PlannerService(std::shared_ptr<const host::Registry> registry, ServerOptions options,
                               Metrics& metrics, WorkerPool& pool)
    : registry_(std::move(registry)),
      options_(std::move(options)),
      metrics_(metrics),
      pool_(pool),
      auth_(options_.tokens_file),
      limiter_(options_.limits, static_cast<std::size_t>(options_.max_message_bytes)) {}

namespace {
void audit(const Caller& caller, Method method, const std::string& robot_id, const grpc::Status& outcome) {
  const std::string who = caller.identity.empty() ? std::string("-") : caller.identity;
  const std::string robot = robot_id.empty() ? std::string("-") : robot_id;
  if (outcome.ok()) {
    spdlog::info("audit identity={} via={} peer={} method={} robot_id={} outcome=OK", who, caller.via,
                 caller.peer, methodName(method), robot);
  } else {
    spdlog::warn("audit identity={} via={} peer={} method={} robot_id={} outcome={} ({})", who, caller.via,
                 caller.peer, methodName(method), robot, api::codeName(outcome.error_code()),
                 outcome.error_message());
  }
}
}  // namespace

grpc::Status PlannerService::authenticateCall(const grpc::ServerContextBase& context, Method method,
                                              Caller& caller) {
  grpc::Status st = auth_.authenticate(context, caller);
  if (!st.ok()) {
    metrics_.authRefused("UNAUTHENTICATED", methodName(method));
    metrics_.error("UNAUTHENTICATED");
    audit(caller, method, {}, st);
  }
  return st;
}

grpc::Status PlannerService::authorizeCall(const Caller& caller, Method method, const std::string& robot_id) {
  grpc::Status st = authorize(caller, method, robot_id);
  if (!st.ok()) {
    metrics_.authRefused("PERMISSION_DENIED", methodName(method));
    metrics_.error("PERMISSION_DENIED");
  }
  // With authentication off every call would be audited as the anonymous admin: only refusals are.
  if (auth_.enabled() || !st.ok()) audit(caller, method, robot_id, st);
  return st;
}

grpc::Status PlannerService::limitRefused(const LimitRefusal& refusal) {
  metrics_.limitRefused(refusal.limit);
  metrics_.error("RESOURCE_EXHAUSTED");
  spdlog::warn("limit: {}", refusal.message);
  return {grpc::StatusCode::RESOURCE_EXHAUSTED, refusal.message};
}

PlannerService::~PlannerService() = default;

grpc::ServerBidiReactor<v1::ClientMessage, v1::ServerMessage>* PlannerService::Navigate(
    grpc::CallbackServerContext* context) {
  return NavigateStream::start(*this, context);
}

PlannerService::Claim PlannerService::claimRobot(const std::string& robot_id,
                                                 const std::shared_ptr<NavigateStream>& stream) {
  std::lock_guard lock(mutex_);
  Claim claim;
  if (draining_) {
    claim.status = drainStatus();
    return claim;
  }
  auto it = by_robot_.find(robot_id);
  std::shared_ptr<NavigateStream> older = it == by_robot_.end() ? nullptr : it->second.lock();
  if (older && older->identity() != stream->identity()) {
    metrics_.authRefused("PERMISSION_DENIED", methodName(Method::kNavigate));
    claim.status = grpc::Status(grpc::StatusCode::PERMISSION_DENIED,
                                "hello: robot '" + robot_id +
                                    "' has a session opened by another identity; only the same identity "
                                    "may replace it");
    return claim;
  }
  if (!older &&
      by_robot_.size() - (it == by_robot_.end() ? 0 : 1) >= static_cast<std::size_t>(options_.max_sessions)) {
    claim.status =
        grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED, "hello: the server has its maximum of " +
                                                               std::to_string(options_.max_sessions) +
                                                               " sessions (server.max_sessions)");
    return claim;
  }
  by_robot_[robot_id] = stream;
  streams_[stream.get()] = stream;
  claim.replaced = std::move(older);
  return claim;
}

void PlannerService::streamDone(NavigateStream* stream, const std::string& robot_id) {
  std::lock_guard lock(mutex_);
  streams_.erase(stream);
  const auto it = by_robot_.find(robot_id);
  if (it != by_robot_.end()) {
    const auto current = it->second.lock();
    if (!current || current.get() == stream) by_robot_.erase(it);
  }
}

grpc::Status drainStatus() {
  return {grpc::StatusCode::UNAVAILABLE,
          "move: the server is draining (a restart or a scale-down): resume the session on another replica"};
}

std::string PlannerService::replicaId() const {
  std::lock_guard lock(mutex_);
  return replica_id_;
}

void PlannerService::setReplicaId(std::string id) {
  std::lock_guard lock(mutex_);
  replica_id_ = std::move(id);
}

std::uint64_t PlannerService::nextSessionId() {
  std::lock_guard lock(mutex_);
  return ++session_counter_;
}

void PlannerService::beginDrain() {
  std::vector<std::shared_ptr<NavigateStream>> open;
  {
    std::lock_guard lock(mutex_);
    draining_ = true;
    for (const auto& [ptr, weak] : streams_) {
      if (auto s = weak.lock()) open.push_back(std::move(s));
    }
  }
  spdlog::info("draining: ending {} open session(s) after their running cycles", open.size());
  for (const auto& s : open) s->drain();
}

namespace {
/// A Plan call. Its reactor hears when the call is cancelled (by the client, its deadline, or the
/// server's shutdown at the end of a drain), so the plan running for it stops too. gRPC keeps the
/// call (request, response, this reactor) until Finish; OnDone deletes the reactor after it.
class PlanCall final : public grpc::ServerUnaryReactor {
 public:
  std::atomic<bool> cancelled{false};
  void OnCancel() override { cancelled = true; }
  void OnDone() override { delete this; }
};
}  // namespace

grpc::ServerUnaryReactor* PlannerService::Plan(grpc::CallbackServerContext* context,
                                               const v1::PlanRequest* request, v1::PlanResponse* response) {
  auto* call = new PlanCall;
  const auto refuse = [&](grpc::StatusCode code, const std::string& message) {
    metrics_.error(codeName(code));
    call->Finish(grpc::Status(code, message));
    return call;
  };
  const auto refused = [&](const grpc::Status& status) {
    call->Finish(status);
    return call;
  };
  Caller caller;
  if (auto st = authenticateCall(*context, Method::kPlan, caller); !st.ok()) return refused(st);
  if (auto st = authorizeCall(caller, Method::kPlan); !st.ok()) return refused(st);
  const std::string limit_key = caller.identity.empty() ? peerHost(caller.peer) : caller.identity;
  if (auto r = limiter_.admit(limit_key, request->ByteSizeLong()); r.refused())
    return refused(limitRefused(r));
  {
    std::lock_guard lock(mutex_);
    if (draining_) return refuse(grpc::StatusCode::UNAVAILABLE, "plan: the server is shutting down");
  }
  const auto rpc_deadline = context->deadline();
  const auto queued_at = SteadyClock::now();
  // Plan calls have their own bounded lane on the worker pool: a burst of them is refused, not
  // queued in front of the robots' cycles.
  const bool queued = pool_.tryPostPlan([this, call, request, response, rpc_deadline, queued_at] {
    runPlan(*call, call->cancelled, *request, *response, rpc_deadline, queued_at);
  });
  if (!queued) {
    return refuse(
        grpc::StatusCode::RESOURCE_EXHAUSTED,
        "plan: " + std::to_string(pool_.maxQueuedPlans()) +
            " Plan calls are already waiting for a worker (server.max_queued_plans); try again later");
  }
  return call;
}

void PlannerService::runPlan(grpc::ServerUnaryReactor& call, const std::atomic<bool>& cancelled,
                             const v1::PlanRequest& request, v1::PlanResponse& response,
                             std::chrono::system_clock::time_point rpc_deadline,
                             SteadyClock::time_point queued_at) {
  const auto fail = [&](grpc::StatusCode code, const std::string& message) {
    metrics_.error(codeName(code));
    call.Finish(grpc::Status(code, message));
  };
  // What waited too long is not run: its caller has given up, or will before it is done.
  const double waited_ms = std::chrono::duration<double, std::milli>(SteadyClock::now() - queued_at).count();
  if (cancelled) return fail(grpc::StatusCode::CANCELLED, "plan: cancelled while it waited for a worker");
  if (rpc_deadline != std::chrono::system_clock::time_point::max() &&
      std::chrono::system_clock::now() >= rpc_deadline) {
    return fail(grpc::StatusCode::DEADLINE_EXCEEDED, "plan: its deadline passed while it waited " +
                                                         std::to_string(std::lround(waited_ms)) +
                                                         " ms for a worker");
  }
  if (waited_ms > options_.plan_queue_timeout_ms) {
    return fail(grpc::StatusCode::DEADLINE_EXCEEDED,
                "plan: waited " + std::to_string(std::lround(waited_ms)) +
                    " ms for a worker, more than server.plan_queue_timeout_ms = " +
                    std::to_string(std::lround(options_.plan_queue_timeout_ms)));
  }
  const std::string name = request.profile().empty() ? "default" : request.profile();
  const host::ResolvedProfile* profile = registry_->profile(name);
  if (profile == nullptr) return fail(grpc::StatusCode::NOT_FOUND, "profile: unknown profile '" + name + "'");
  if (!request.has_map()) return fail(grpc::StatusCode::INVALID_ARGUMENT, "map: is missing");
  if (!request.has_start()) return fail(grpc::StatusCode::INVALID_ARGUMENT, "start: is missing");
  if (!request.has_goal()) return fail(grpc::StatusCode::INVALID_ARGUMENT, "goal: is missing");
  plugin::PlanRequest req;
  try {
    (void)api::checkedDeadlineMs(request.deadline_ms(), "deadline_ms");
    api::MapLimits limits;
    limits.max_cells = options_.max_map_cells;
    req.map = std::make_shared<const CostMap>(api::fromMessage(request.map(), "map", limits));
    req.start = api::fromMessage(request.start(), "start");
    req.goal = api::fromMessage(request.goal(), "goal");
    api::requireOnMap(req.start.pose, *req.map, "start.pose");
    api::requireOnMap(req.goal, *req.map, "goal");
  } catch (const api::LimitError& e) {
    return fail(grpc::StatusCode::RESOURCE_EXHAUSTED, e.what());
  } catch (const api::WireError& e) {
    return fail(grpc::StatusCode::INVALID_ARGUMENT, e.what());
  }
  req.record_search_sets = request.record_search_sets();
  req.motions = api::fromMessage(request.motions());
  StopCondition stop;
  stop.cancel = &cancelled;
  if (rpc_deadline != std::chrono::system_clock::time_point::max()) {
    stop.deadline = SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(
                                             rpc_deadline - std::chrono::system_clock::now());
  }
  if (request.deadline_ms() > 0.0) {
    stop = stop.tightenedBy(std::chrono::duration_cast<std::chrono::nanoseconds>(
        std::chrono::duration<double, std::milli>(request.deadline_ms())));
  }
  if (request.max_expansions() > 0) stop.max_expansions = request.max_expansions();
  plugin::PlanResult res;
  try {
    auto ctx = host::makeContext(profile->search_space);
    if (auto st = ctx->plan(req, stop, res); !st.ok()) return fail(toGrpcCode(st.code), st.message);
    if (cancelled) return fail(grpc::StatusCode::CANCELLED, "plan: cancelled");
    bool collision_free = false;
    if (res.found) {
      PathEvaluation check;
      if (auto st = ctx->evaluate({req.map, res.trajectory, req.start.speed}, check); !st.ok()) {
        return fail(toGrpcCode(st.code), st.message);
      }
      collision_free = check.collision_free;
    }
    api::toMessage(res.trajectory, *response.mutable_trajectory());
    response.set_cost(res.found ? res.cost : 0.0);
    response.set_collision_free(collision_free);
    api::toMessage(res, *response.mutable_search());
    response.set_search_space(profile->search_space_id);
    response.set_plugin(profile->search_space_type);
  } catch (const std::exception& e) {
    return fail(grpc::StatusCode::INTERNAL, std::string("plan: ") + e.what());
  }
  call.Finish(grpc::Status::OK);
}

grpc::ServerUnaryReactor* PlannerService::ListProfiles(grpc::CallbackServerContext* context,
                                                       const v1::ListProfilesRequest* /*request*/,
                                                       v1::ListProfilesResponse* response) {
  auto* reactor = context->DefaultReactor();
  Caller caller;
  grpc::Status st = authenticateCall(*context, Method::kListProfiles, caller);
  if (st.ok()) st = authorizeCall(caller, Method::kListProfiles);
  if (!st.ok()) {
    reactor->Finish(st);
    return reactor;
  }
  for (const auto& [name, p] : registry_->profiles()) {
    auto* m = response->add_profiles();
    m->set_name(name);
    m->set_search_space(p.search_space_id);
    m->set_arbiter(p.arbiter_id);
    m->set_robot(p.robot_id);
  }
  for (const auto& p : registry_->searchSpaces()) describe(p, "search_space", *response->add_plugins());
  for (const auto& p : registry_->arbiters()) describe(p, "arbiter", *response->add_plugins());
  response->set_abi_version(plugin::kAbiVersion);
  response->set_server_version(TSEASL_VERSION);
  reactor->Finish(grpc::Status::OK);
  return reactor;
}

}  // namespace tseasl::server
