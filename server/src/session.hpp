#pragma once
// One robot's planning session, free of gRPC: the latest map, state and goal the robot sent, its
// own search and arbiter contexts, and the cycle counter. Not thread-safe: the stream applies
// messages and prepares cycles under its lock; one worker at a time runs a prepared cycle.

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
};

class Session {
 public:
  /// Creates the session's contexts from the profile; throws tseasl::Error when a plugin cannot.
  /// `motions`: what the robot said it can follow; its plans use those of them the profile's robot
  /// model allows (motions()).
  Session(std::string robot_id, const host::ResolvedProfile& profile, api::MapLimits limits,
          MotionFilter motions = {false, false});

  [[nodiscard]] const std::string& robotId() const { return robot_id_; }
  [[nodiscard]] const host::ResolvedProfile& profile() const { return profile_; }
  [[nodiscard]] std::uint64_t cycles() const { return cycle_; }
  /// The skid-steer motions this session's plans may use.
  [[nodiscard]] const MotionFilter& motions() const { return motions_; }

  /// Applies a map, patch, state or goal message; an error leaves the session as it was.
  [[nodiscard]] std::optional<MessageError> apply(const v1::ClientMessage& message);
  /// Applies the patch and state a cycle request carries (before its cycle); an error changes
  /// nothing.
  [[nodiscard]] std::optional<MessageError> applyCycleInputs(const v1::CycleRequest& request);

  /// Checks that a cycle can run (map, state and goal present and on the map) and snapshots it.
  [[nodiscard]] std::variant<CycleJob, MessageError> prepareCycle(const v1::CycleRequest& request,
                                                                  std::uint64_t sequence,
                                                                  SteadyClock::time_point rpc_deadline);

  /// Runs a prepared cycle with the session's contexts and fills the result message. Errors
  /// (a plugin failing, throwing or overrunning the deadline by more than `grace`) come back
  /// as MessageError with the code of the failure.
  [[nodiscard]] std::optional<MessageError> run(const CycleJob& job, const std::atomic<bool>& cancel,
                                                std::chrono::duration<double, std::milli> grace,
                                                v1::CycleResult& out, std::string& route);

 private:
  std::optional<MessageError> applyPatch(const v1::MapPatch& message, const std::string& field);

  std::string robot_id_;
  host::ResolvedProfile profile_;
  api::MapLimits limits_;
  std::shared_ptr<plugin::SearchContext> search_;
  std::shared_ptr<plugin::ArbiterContext> arbiter_;
  MotionFilter motions_;

  std::shared_ptr<const CostMap> map_;
  std::uint64_t map_version_ = 0;
  std::optional<RobotState> state_;
  std::optional<Pose2> goal_;
  std::uint64_t client_goal_id_ = 0;
  std::uint64_t goal_serial_ = 0;  ///< changes with every new goal (id or pose)
  std::uint64_t cycle_ = 0;
};

}  // namespace tseasl::server
