#pragma once
// The one place where core types and tseasl.v1 messages are converted (used by the server and
// by sdk/client). Conversions from messages validate what they read and throw
// tseasl::api::WireError naming the field at fault (e.g. "map.info.resolution").

#include "tseasl/core/costmap.hpp"
#include "tseasl/core/lattice.hpp"
#include "tseasl/core/robot_model.hpp"
#include "tseasl/core/trajectory.hpp"
#include "tseasl/v1/planning.pb.h"
#include "tseasl/v1/types.pb.h"

#include <grpcpp/support/status.h>

#include <cstddef>
#include <stdexcept>
#include <string>

namespace tseasl::api {

/// A message that cannot be converted: `field` names what is wrong in it.
class WireError : public std::runtime_error {
 public:
  WireError(std::string field, const std::string& what)
      : std::runtime_error(field + ": " + what), field_(std::move(field)) {}
  [[nodiscard]] const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// A well-formed message over one of the server's limits (RESOURCE_EXHAUSTED rather than
/// INVALID_ARGUMENT).
class LimitError : public WireError {
 public:
  using WireError::WireError;
};

/// Limits applied while reading maps (0: none).
struct MapLimits {
  std::size_t max_cells = 0;
};

// Core -> message.
void toMessage(const Pose2& pose, v1::Pose2& out);
void toMessage(const RobotState& state, v1::RobotState& out);
void toMessage(const GridInfo& info, v1::GridInfo& out);
void toMessage(const CostMap& map, v1::CostMap& out);
void toMessage(const MapPatch& patch, v1::MapPatch& out);
void toMessage(const Trajectory& trajectory, v1::Trajectory& out);
void toMessage(const MotionFilter& motions, v1::MotionCapabilities& out);

// Message -> core, validated. `field` is the name the message has in its request.
[[nodiscard]] Pose2 fromMessage(const v1::Pose2& msg, const std::string& field);
[[nodiscard]] RobotState fromMessage(const v1::RobotState& msg, const std::string& field);
[[nodiscard]] GridInfo fromMessage(const v1::GridInfo& msg, const std::string& field,
                                   const MapLimits& limits);
[[nodiscard]] CostMap fromMessage(const v1::CostMap& msg, const std::string& field, const MapLimits& limits);
/// Checks the patch against the map it will be written into.
[[nodiscard]] MapPatch fromMessage(const v1::MapPatch& msg, const std::string& field, const GridInfo& map);
/// Unchecked: for trajectories a server sent (the client's side).
[[nodiscard]] Trajectory fromMessage(const v1::Trajectory& msg);
/// The most points, and the longest step between two, of a trajectory a client sends back
/// (ResumeRecord.trajectory).
inline constexpr int kMaxClientTrajectoryPoints = 100000;
inline constexpr double kMaxClientTrajectoryStepM = 10.0;  ///< in x, y and in s
inline constexpr double kMaxClientTrajectoryStepS = 600.0;
/// A trajectory from a client, checked: 2 to kMaxClientTrajectoryPoints points, every value
/// finite, positions within the frame a map may have, s and t within +-1e9 and never
/// decreasing, speeds within kMaxStateSpeed, steps of at most kMaxClientTrajectoryStepM (in the
/// plane and in s) and kMaxClientTrajectoryStepS; WireError naming the point.
[[nodiscard]] Trajectory checkedTrajectory(const v1::Trajectory& msg, const std::string& field);
[[nodiscard]] MotionFilter fromMessage(const v1::MotionCapabilities& msg);

/// "INVALID_ARGUMENT", "NOT_FOUND", ...: the name of a gRPC status code (logs, metrics, messages).
[[nodiscard]] const char* codeName(grpc::StatusCode code);
/// "first_cycle", "new_cheaper", ...: the name of a route (as the plugins' toString(Route) names it).
[[nodiscard]] const char* routeName(v1::Route route);

/// Throws WireError(field) unless the pose lies inside the map.
void requireOnMap(const Pose2& pose, const CostMap& map, const std::string& field);

/// The longest planning budget a request may ask for (deadline_ms): an hour. A longer one is as
/// good as none, and much larger values would overflow the clocks they are added to.
inline constexpr double kMaxDeadlineMs = 3.6e6;
/// A request's deadline_ms: finite, >= 0 (0: none) and at most kMaxDeadlineMs; WireError naming
/// `field` otherwise.
[[nodiscard]] double checkedDeadlineMs(double value, const std::string& field);

}  // namespace tseasl::api
