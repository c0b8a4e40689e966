#pragma once
// One robot's planning session, free of gRPC, in two parts that two threads use: the inputs
// (the latest map, state and goal the robot sent, the cycle counter), which the stream applies
// messages to and prepares cycles from under its lock, and the planner (its own search and
// arbiter contexts), which one worker at a time runs a prepared cycle with. A prepared cycle
// shares nothing mutable with the inputs (the map is copy-on-write).

#include "tseasl/api/convert.hpp"
#include "tseasl/host/registry.hpp"
#include "tseasl/v1/planning.pb.h"

#include <grpcpp/support/status.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <variant>

namespace tseasl::server {

/// An error about one client message or cycle (the session goes on).
struct MessageError {
  grpc::StatusCode code = grpc::StatusCode::INVALID_ARGUMENT;
  std::string field;
  std::string message;
};

/// The gRPC code of a plugin status.
[[nodiscard]] grpc::StatusCode toGrpcCode(plugin::StatusCode code);
using api::codeName;

/// Everything a cycle needs, snapshot under the stream's lock.
struct CycleJob {
  plugin::CycleInput input;
  std::uint64_t sequence = 0;
  SteadyClock::time_point requested;
  /// Explicit deadline (request or RPC), max() when none.
  SteadyClock::time_point deadline = SteadyClock::time_point::max();
  std::uint64_t max_expansions = 0;
  std::uint64_t map_version = 0;
  /// The hello's resume record, for the session's first cycle: t_prev to start from.
  std::shared_ptr<const Trajectory> resume;
  /// Why a resume record waiting for this cycle was not used (answered as an Error).
  std::optional<MessageError> resume_dropped;
};

/// What a robot has sent: its map (patches applied copy-on-write), state and goal, and the
/// cycle count. Used by the stream's reactor under the stream's lock only.
class SessionInputs {
 public:
  /// `motions`: what the robot said it can follow, kept as far as `robot` allows them.
  SessionInputs(const RobotModel& robot, api::MapLimits limits, MotionFilter motions);

  [[nodiscard]] std::uint64_t cycles() const { return cycle_; }
  /// The skid-steer motions this session's plans may use.
  [[nodiscard]] const MotionFilter& motions() const { return motions_; }

  /// Keeps a hello's resume record for the first cycle and continues the cycle numbers after its
  /// last_cycle; an error (a malformed record, naming its field) keeps nothing.
  [[nodiscard]] std::optional<MessageError> setResume(const v1::ResumeRecord& record);
  [[nodiscard]] bool resumePending() const { return resume_ != nullptr; }

  /// Applies a map, patch, state or goal message; an error leaves the inputs as they were.
  [[nodiscard]] std::optional<MessageError> apply(const v1::ClientMessage& message);
  /// Applies the patch and state a cycle request carries (before its cycle); an error changes
  /// nothing.
  [[nodiscard]] std::optional<MessageError> applyCycleInputs(const v1::CycleRequest& request);

  /// Checks that a cycle can run (map, state and goal present and on the map) and snapshots it:
  /// the job shares the map, so later patches do not change what the cycle sees.
  [[nodiscard]] std::variant<CycleJob, MessageError> prepareCycle(const v1::CycleRequest& request,
                                                                  std::uint64_t sequence,
                                                                  SteadyClock::time_point rpc_deadline);

 private:
  std::optional<MessageError> applyPatch(const v1::MapPatch& message, const std::string& field);

  api::MapLimits limits_;
  MotionFilter motions_;
  std::shared_ptr<const CostMap> map_;
  std::uint64_t map_version_ = 0;
  std::optional<RobotState> state_;
  std::optional<Pose2> goal_;
  std::uint64_t client_goal_id_ = 0;
  std::uint64_t goal_serial_ = 0;  ///< changes with every new goal (id or pose)
  std::uint64_t cycle_ = 0;
  std::shared_ptr<const Trajectory> resume_;  ///< the hello's resume record, until the first cycle
  std::uint64_t resume_goal_id_ = 0;
};

/// The session's plugin contexts (search space and arbiter, holding t_prev). Used by one worker
/// at a time: the stream runs at most one cycle of its session at once, and never touches these
/// from its reactor.
class CyclePlanner {
 public:
  /// Creates the contexts from the profile; throws tseasl::Error when a plugin cannot.
  explicit CyclePlanner(const host::ResolvedProfile& profile);

  [[nodiscard]] const host::ResolvedProfile& profile() const { return profile_; }

  /// Runs a prepared cycle and fills the result message. Errors (a plugin failing, throwing or
  /// overrunning the deadline by more than `grace`) come back as MessageError with the code of
  /// the failure. A job with a resume record starts from it (CycleResult.resumed); when the
  /// arbiter cannot resume, `resume_note` says why and the cycle is a first cycle.
  [[nodiscard]] std::optional<MessageError> run(const CycleJob& job, const std::atomic<bool>& cancel,
                                                std::chrono::duration<double, std::milli> grace,
                                                v1::CycleResult& out, std::string& route,
                                                std::string& resume_note,
                                                const std::atomic<std::int64_t>* yield_at = nullptr);

 private:
  host::ResolvedProfile profile_;
  std::shared_ptr<plugin::SearchContext> search_;
  std::shared_ptr<plugin::ArbiterContext> arbiter_;
};

/// One robot's session: its inputs (the reactor's, under the stream's lock) and its planner (the
/// worker's), two objects so that neither side can reach the other's state.
struct Session {
  Session(const host::ResolvedProfile& profile, api::MapLimits limits, MotionFilter motions = {false, false})
      : inputs(profile.robot, limits, motions), planner(profile) {}
  SessionInputs inputs;
  CyclePlanner planner;
};

}  // namespace tseasl::server
