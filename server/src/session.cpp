#include "session.hpp"

#include "tseasl/api/plugin_convert.hpp"
#include "tseasl/core/error.hpp"

#include <algorithm>
#include <cmath>

namespace tseasl::server {

static_assert(static_cast<int>(plugin::Route::kNoPath) == v1::ROUTE_NO_PATH &&
                  static_cast<int>(plugin::Route::kNewBeyondDistance) == v1::ROUTE_NEW_BEYOND_DISTANCE &&
                  static_cast<int>(plugin::Route::kFirstCycle) == v1::ROUTE_FIRST_CYCLE &&
                  static_cast<int>(plugin::Route::kPreviousRejoined) == v1::ROUTE_PREVIOUS_REJOINED &&
                  static_cast<int>(plugin::Route::kNewUncompared) == v1::ROUTE_NEW_UNCOMPARED,
              "plugin::Route and tseasl.v1.Route must number the routes alike");

grpc::StatusCode toGrpcCode(plugin::StatusCode code) {
  using P = plugin::StatusCode;
  switch (code) {
    case P::kOk: return grpc::StatusCode::OK;
    case P::kInvalidArgument: return grpc::StatusCode::INVALID_ARGUMENT;
    case P::kNotFound: return grpc::StatusCode::NOT_FOUND;
    case P::kFailedPrecondition: return grpc::StatusCode::FAILED_PRECONDITION;
    case P::kResourceExhausted: return grpc::StatusCode::RESOURCE_EXHAUSTED;
    case P::kDeadlineExceeded: return grpc::StatusCode::DEADLINE_EXCEEDED;
    case P::kCancelled: return grpc::StatusCode::CANCELLED;
    case P::kUnimplemented: return grpc::StatusCode::UNIMPLEMENTED;
    case P::kInternal: return grpc::StatusCode::INTERNAL;
  }
  return grpc::StatusCode::UNKNOWN;
}

SessionInputs::SessionInputs(const RobotModel& robot, api::MapLimits limits, MotionFilter motions)
    : limits_(limits),
      motions_{motions.reverse && robot.reverse.enabled, motions.turn_in_place && robot.turn_in_place} {}

CyclePlanner::CyclePlanner(const host::ResolvedProfile& profile)
    : profile_(profile),
      search_(host::makeContext(profile.search_space)),
      arbiter_(host::makeContext(profile.arbiter)) {}

namespace {
/// Runs `f`, turning the conversion layer's exceptions into the error they name.
template <class F>
std::optional<MessageError> guarded(F&& f) {
  try {
    return f();
  } catch (const api::LimitError& e) {
    return MessageError{grpc::StatusCode::RESOURCE_EXHAUSTED, e.field(), e.what()};
  } catch (const api::WireError& e) {
    return MessageError{grpc::StatusCode::INVALID_ARGUMENT, e.field(), e.what()};
  } catch (const Error& e) {
    return MessageError{grpc::StatusCode::INVALID_ARGUMENT, "payload", e.what()};
  }
}
}  // namespace

std::optional<MessageError> SessionInputs::applyPatch(const v1::MapPatch& message, const std::string& field) {
  if (!map_) return MessageError{grpc::StatusCode::FAILED_PRECONDITION, field, "a patch before any map"};
  const MapPatch patch = api::fromMessage(message, field, map_->info());
  // Copy on write: a running cycle may still read the current map.
  auto next = std::make_shared<CostMap>(*map_);
  next->applyPatch(patch);
  map_ = std::move(next);
  ++map_version_;
  return std::nullopt;
}

std::optional<MessageError> SessionInputs::apply(const v1::ClientMessage& message) {
  return guarded([&]() -> std::optional<MessageError> {
    switch (message.payload_case()) {
      case v1::ClientMessage::kMap:
        map_ = std::make_shared<const CostMap>(api::fromMessage(message.map(), "map", limits_));
        ++map_version_;
        return std::nullopt;
      case v1::ClientMessage::kPatch: return applyPatch(message.patch(), "patch");
      case v1::ClientMessage::kState:
        state_ = api::fromMessage(message.state(), "state");  // names a missing pose too
        return std::nullopt;
      case v1::ClientMessage::kGoal: {
        if (!message.goal().has_pose())
          return MessageError{grpc::StatusCode::INVALID_ARGUMENT, "goal.pose", "is missing"};
        const Pose2 goal = api::fromMessage(message.goal().pose(), "goal.pose");
        const bool same = goal_ && client_goal_id_ == message.goal().goal_id() && goal_->x == goal.x &&
                          goal_->y == goal.y && goal_->yaw == goal.yaw;
        if (!same) ++goal_serial_;
        goal_ = goal;
        client_goal_id_ = message.goal().goal_id();
        return std::nullopt;
      }
      case v1::ClientMessage::kHello:
        return MessageError{grpc::StatusCode::FAILED_PRECONDITION, "hello",
                            "the session already has a hello"};
      case v1::ClientMessage::kCycle:
      case v1::ClientMessage::PAYLOAD_NOT_SET:
        return MessageError{grpc::StatusCode::INVALID_ARGUMENT, "payload", "the message carries nothing"};
    }
    return MessageError{grpc::StatusCode::INVALID_ARGUMENT, "payload", "unknown payload"};
  });
}

std::optional<MessageError> SessionInputs::setResume(const v1::ResumeRecord& record) {
  return guarded([&]() -> std::optional<MessageError> {
    // Cycle numbers go on after the robot's last one; far below the counter's end.
    constexpr std::uint64_t kMaxCycle = std::uint64_t{1} << 53;
    if (record.last_cycle() > kMaxCycle) {
      return MessageError{grpc::StatusCode::INVALID_ARGUMENT, "hello.resume.last_cycle",
                          "must be at most 2^53, not " + std::to_string(record.last_cycle())};
    }
    resume_ = std::make_shared<const Trajectory>(
        api::checkedTrajectory(record.trajectory(), "hello.resume.trajectory"));
    resume_goal_id_ = record.goal_id();
    cycle_ = record.last_cycle();
    return std::nullopt;
  });
}

std::optional<MessageError> SessionInputs::applyCycleInputs(const v1::CycleRequest& request) {
  return guarded([&]() -> std::optional<MessageError> {
    // The state is checked before the patch changes anything, so an error changes nothing.
    std::optional<RobotState> state;
    if (request.has_state()) state = api::fromMessage(request.state(), "cycle.state");
    if (request.has_patch()) {
      if (auto err = applyPatch(request.patch(), "cycle.patch")) return err;
    }
    if (state) state_ = *state;
    return std::nullopt;
  });
}

std::variant<CycleJob, MessageError> SessionInputs::prepareCycle(const v1::CycleRequest& request,
                                                                 std::uint64_t sequence,
                                                                 SteadyClock::time_point rpc_deadline) {
  const auto missing = [](const char* what) {
    return MessageError{grpc::StatusCode::FAILED_PRECONDITION, "cycle",
                        std::string("a cycle before any ") + what + " was sent"};
  };
  if (!map_) return missing("map");
  if (!state_) return missing("state");
  if (!goal_) return missing("goal");
  try {
    api::requireOnMap(state_->pose, *map_, "state.pose");
    api::requireOnMap(*goal_, *map_, "goal.pose");
  } catch (const api::WireError& e) {
    return MessageError{grpc::StatusCode::INVALID_ARGUMENT, e.field(), e.what()};
  }
  try {
    (void)api::checkedDeadlineMs(request.deadline_ms(), "cycle.deadline_ms");
  } catch (const api::WireError& e) {
    return MessageError{grpc::StatusCode::INVALID_ARGUMENT, e.field(), e.what()};
  }
  CycleJob job;
  job.requested = SteadyClock::now();
  job.sequence = sequence;
  job.deadline = rpc_deadline;
  if (request.deadline_ms() > 0.0) {
    const auto d = job.requested + std::chrono::duration_cast<SteadyClock::duration>(
                                       std::chrono::duration<double, std::milli>(request.deadline_ms()));
    job.deadline = std::min(job.deadline, d);
  }
  job.max_expansions = request.max_expansions();
  job.map_version = map_version_;
  job.input.map = map_;
  job.input.state = *state_;
  job.input.goal = *goal_;
  job.input.goal_id = goal_serial_;
  job.input.cycle = ++cycle_;
  job.input.record_search_sets = request.record_search_sets();
  job.input.motions = motions_;
  if (resume_) {
    // The first cycle: resume only for the goal the trajectory was planned for, on this map.
    const auto off_map =
        std::find_if(resume_->points.begin(), resume_->points.end(),
                     [&](const TrajectoryPoint& p) { return !map_->containsWorld(p.x, p.y); });
    if (client_goal_id_ != resume_goal_id_) {
      job.resume_dropped = MessageError{grpc::StatusCode::FAILED_PRECONDITION, "hello.resume.goal_id",
                                        "the record is for goal " + std::to_string(resume_goal_id_) +
                                            ", the session's goal is " + std::to_string(client_goal_id_) +
                                            ": a first cycle instead"};
    } else if (off_map != resume_->points.end()) {
      job.resume_dropped = MessageError{
          grpc::StatusCode::INVALID_ARGUMENT,
          "hello.resume.trajectory.points[" + std::to_string(off_map - resume_->points.begin()) + "]",
          "lies outside the session's map: a first cycle instead"};
    } else {
      job.resume = std::move(resume_);
    }
    resume_.reset();
  }
  return job;
}

std::optional<MessageError> CyclePlanner::run(const CycleJob& job, const std::atomic<bool>& cancel,
                                              std::chrono::duration<double, std::milli> grace,
                                              v1::CycleResult& out, std::string& route,
                                              std::string& resume_note,
                                              const std::atomic<std::int64_t>* yield_at) {
  // Only failures say where they happened: no string is built on a cycle that succeeds.
  const auto where = [&] {
    return "profile '" + profile_.name + "' (" + profile_.search_space_id + " + " + profile_.arbiter_id +
           "), cycle " + std::to_string(job.input.cycle);
  };
  if (const auto now = SteadyClock::now(); now >= job.deadline) {
    // Expired while queued (an overloaded server): fail at once instead of planning for nobody,
    // so that the queue drains and the cycles still in time are served.
    const double waited = std::chrono::duration<double, std::milli>(now - job.requested).count();
    return MessageError{grpc::StatusCode::DEADLINE_EXCEEDED, "cycle",
                        where() + ": waited " + std::to_string(waited) +
                            " ms for a planning thread, past its deadline (the server is overloaded)"};
  }
  StopCondition stop;
  stop.deadline = job.deadline;
  stop.cancel = &cancel;
  stop.yield_at = yield_at;
  if (job.max_expansions > 0) stop.max_expansions = job.max_expansions;
  const auto started = SteadyClock::now();
  plugin::CycleResult result;
  bool resumed = false;
  if (job.resume) {
    // An arbiter that cannot resume says so; the cycle is then a first cycle.
    const plugin::Status rs = arbiter_->resume(*job.resume, job.input.goal_id);
    resumed = rs.ok();
    if (!rs.ok()) resume_note = rs.toString();
  }
  const plugin::Status st = arbiter_->runCycle(job.input, *search_, stop, result);
  const auto finished = SteadyClock::now();
  if (!st.ok()) {
    // The arbiter's t_prev is no longer trustworthy after a failure inside a cycle.
    arbiter_->reset();
    return MessageError{toGrpcCode(st.code), "cycle", where() + ": " + st.message};
  }
  if (job.deadline != SteadyClock::time_point::max() && finished > job.deadline + grace) {
    arbiter_->reset();
    const double over = std::chrono::duration<double, std::milli>(finished - job.deadline).count();
    return MessageError{
        grpc::StatusCode::DEADLINE_EXCEEDED, "cycle",
        where() + ": the plugins overran the cycle's deadline by " + std::to_string(over) + " ms"};
  }
  out.set_cycle(job.input.cycle);
  api::toMessage(result.selected, *out.mutable_selected());
  const bool kept_previous = result.decision.route == plugin::Route::kPreviousKept ||
                             result.decision.route == plugin::Route::kPreviousRepaired ||
                             result.decision.route == plugin::Route::kPreviousRejoined;
  if (kept_previous) api::toMessage(result.t_now, *out.mutable_t_now());  // otherwise it is `selected`
  api::toMessage(result.decision, *out.mutable_decision());
  api::toMessage(result.plan, *out.mutable_search());
  out.set_cycle_ms(std::chrono::duration<double, std::milli>(finished - started).count());
  out.set_queue_ms(std::chrono::duration<double, std::milli>(started - job.requested).count());
  out.set_map_version(job.map_version);
  out.set_resumed(resumed);
  route = plugin::toString(result.decision.route);
  return std::nullopt;
}

}  // namespace tseasl::server
