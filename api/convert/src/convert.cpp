#include "tseasl/api/convert.hpp"

#include <cmath>
#include <limits>

namespace tseasl::api {

static_assert(static_cast<int>(Direction::kForward) == v1::DIRECTION_FORWARD &&
                  static_cast<int>(Direction::kReverse) == v1::DIRECTION_REVERSE &&
                  static_cast<int>(Direction::kTurnInPlace) == v1::DIRECTION_TURN_IN_PLACE,
              "tseasl::Direction and tseasl.v1.Direction must number the directions alike");

namespace {

double finite(double v, const std::string& field) {
  if (!std::isfinite(v)) throw WireError(field, "must be a finite number");
  return v;
}

}  // namespace

void toMessage(const Pose2& pose, v1::Pose2& out) {
  out.set_x(pose.x);
  out.set_y(pose.y);
  out.set_yaw(pose.yaw);
}

void toMessage(const RobotState& state, v1::RobotState& out) {
  toMessage(state.pose, *out.mutable_pose());
  out.set_speed(state.speed);
}

void toMessage(const GridInfo& info, v1::GridInfo& out) {
  out.set_resolution(info.resolution);
  out.set_width(static_cast<std::uint32_t>(info.width));
  out.set_height(static_cast<std::uint32_t>(info.height));
  out.set_origin_x(info.origin_x);
  out.set_origin_y(info.origin_y);
  out.set_frame_id(info.frame_id);
}

void toMessage(const CostMap& map, v1::CostMap& out) {
  toMessage(map.info(), *out.mutable_info());
  out.set_cells(map.cells().data(), map.cells().size());
  out.mutable_elevation()->Assign(map.elevation().begin(), map.elevation().end());
}

void toMessage(const MapPatch& patch, v1::MapPatch& out) {
  out.set_x(static_cast<std::uint32_t>(patch.x));
  out.set_y(static_cast<std::uint32_t>(patch.y));
  out.set_width(static_cast<std::uint32_t>(patch.width));
  out.set_height(static_cast<std::uint32_t>(patch.height));
  out.set_cells(patch.cells.data(), patch.cells.size());
  out.mutable_elevation()->Assign(patch.elevation.begin(), patch.elevation.end());
}

void toMessage(const Trajectory& trajectory, v1::Trajectory& out) {
  out.clear_points();
  out.mutable_points()->Reserve(static_cast<int>(trajectory.size()));
  for (const auto& p : trajectory.points) {
    auto* m = out.add_points();
    m->set_x(p.x);
    m->set_y(p.y);
    m->set_yaw(p.yaw);
    m->set_kappa(p.kappa);
    m->set_s(p.s);
    m->set_v(p.v);
    m->set_t(p.t);
    m->set_omega(p.omega);
    m->set_direction(static_cast<v1::Direction>(static_cast<int>(p.direction)));
    m->set_roll(p.roll);
    m->set_pitch(p.pitch);
  }
}

void toMessage(const MotionFilter& motions, v1::MotionCapabilities& out) {
  out.set_reverse(motions.reverse);
  out.set_turn_in_place(motions.turn_in_place);
}

MotionFilter fromMessage(const v1::MotionCapabilities& msg) {
  return {msg.reverse(), msg.turn_in_place()};
}

Pose2 fromMessage(const v1::Pose2& msg, const std::string& field) {
  return {finite(msg.x(), field + ".x"), finite(msg.y(), field + ".y"), finite(msg.yaw(), field + ".yaw")};
}

RobotState fromMessage(const v1::RobotState& msg, const std::string& field) {
  if (!msg.has_pose()) throw WireError(field + ".pose", "is missing");
  RobotState s;
  s.pose = fromMessage(msg.pose(), field + ".pose");
  s.speed = finite(msg.speed(), field + ".speed");
  if (!(std::abs(s.speed) <= kMaxStateSpeed)) {
    throw WireError(field + ".speed", "is " + std::to_string(s.speed) + " m/s: must be within +-" +
                                          std::to_string(static_cast<int>(kMaxStateSpeed)) + " m/s");
  }
  return s;
}

namespace {
/// An elevation layer off the wire: none, or one value per cell, each NaN (unknown) or finite
/// within +-kMaxElevation metres.
std::vector<float> elevationOf(const google::protobuf::RepeatedField<float>& values, std::size_t cells,
                               const std::string& field) {
  if (values.empty()) return {};
  if (static_cast<std::size_t>(values.size()) != cells) {
    throw WireError(field, "has " + std::to_string(values.size()) +
                               " values, width * height = " + std::to_string(cells) + " (or none)");
  }
  constexpr float kMaxElevation = 20000.0F;
  for (int k = 0; k < values.size(); ++k) {
    const float z = values[k];
    if (!std::isnan(z) && !(std::abs(z) <= kMaxElevation)) {
      throw WireError(field, "value " + std::to_string(k) + " is " + std::to_string(z) +
                                 ": must be NaN (unknown) or finite within +-20000 m");
    }
  }
  return {values.begin(), values.end()};
}
}  // namespace

GridInfo fromMessage(const v1::GridInfo& msg, const std::string& field, const MapLimits& limits) {
  GridInfo g;
  g.resolution = finite(msg.resolution(), field + ".resolution");
  if (g.resolution <= 0.0) throw WireError(field + ".resolution", "must be > 0 m per cell");
  // Sizes are bounded before converting, so that a huge width cannot overflow anything.
  constexpr std::uint32_t kMaxSide = 1U << 20;
  if (msg.width() == 0 || msg.width() > kMaxSide) {
    throw WireError(field + ".width", "must be between 1 and " + std::to_string(kMaxSide) + " cells");
  }
  if (msg.height() == 0 || msg.height() > kMaxSide) {
    throw WireError(field + ".height", "must be between 1 and " + std::to_string(kMaxSide) + " cells");
  }
  g.width = static_cast<int>(msg.width());
  g.height = static_cast<int>(msg.height());
  if (limits.max_cells != 0 && g.cellCount() > limits.max_cells) {
    throw LimitError(field, "map of " + std::to_string(g.width) + " x " + std::to_string(g.height) +
                                " cells is over the server's limit of " + std::to_string(limits.max_cells) +
                                " cells");
  }
  g.origin_x = finite(msg.origin_x(), field + ".origin_x");
  g.origin_y = finite(msg.origin_y(), field + ".origin_y");
  g.frame_id = msg.frame_id().empty() ? std::string("map") : msg.frame_id();
  if (const std::string problem = g.validate(); !problem.empty()) throw WireError(field, problem);
  return g;
}

CostMap fromMessage(const v1::CostMap& msg, const std::string& field, const MapLimits& limits) {
  if (!msg.has_info()) throw WireError(field + ".info", "is missing");
  GridInfo info = fromMessage(msg.info(), field + ".info", limits);
  if (msg.cells().size() != info.cellCount()) {
    throw WireError(field + ".cells", "has " + std::to_string(msg.cells().size()) +
                                          " bytes, width * height = " + std::to_string(info.cellCount()));
  }
  const auto* data = reinterpret_cast<const std::uint8_t*>(msg.cells().data());
  CostMap map(std::move(info), std::vector<std::uint8_t>(data, data + msg.cells().size()));
  map.setElevation(elevationOf(msg.elevation(), map.cells().size(), field + ".elevation"));
  return map;
}

MapPatch fromMessage(const v1::MapPatch& msg, const std::string& field, const GridInfo& map) {
  const auto fits = [](std::uint64_t start, std::uint64_t size, int limit) {
    return size > 0 && start + size <= static_cast<std::uint64_t>(limit);
  };
  if (!fits(msg.x(), msg.width(), map.width)) {
    throw WireError(field + ".width", "columns " + std::to_string(msg.x()) + " + " +
                                          std::to_string(msg.width()) + " do not fit in the map's " +
                                          std::to_string(map.width));
  }
  if (!fits(msg.y(), msg.height(), map.height)) {
    throw WireError(field + ".height", "rows " + std::to_string(msg.y()) + " + " +
                                           std::to_string(msg.height()) + " do not fit in the map's " +
                                           std::to_string(map.height));
  }
  const std::uint64_t expected = std::uint64_t{msg.width()} * msg.height();
  if (msg.cells().size() != expected) {
    throw WireError(field + ".cells", "has " + std::to_string(msg.cells().size()) +
                                          " bytes, width * height = " + std::to_string(expected));
  }
  MapPatch p;
  p.x = static_cast<int>(msg.x());
  p.y = static_cast<int>(msg.y());
  p.width = static_cast<int>(msg.width());
  p.height = static_cast<int>(msg.height());
  const auto* data = reinterpret_cast<const std::uint8_t*>(msg.cells().data());
  p.cells.assign(data, data + msg.cells().size());
  p.elevation = elevationOf(msg.elevation(), p.cells.size(), field + ".elevation");
  return p;
}

Trajectory fromMessage(const v1::Trajectory& msg) {
  Trajectory t;
  t.points.reserve(static_cast<std::size_t>(msg.points_size()));
  for (const auto& m : msg.points()) {
    // An unknown direction (a newer server's) is read as a forward step.
    const auto d = m.direction() == v1::DIRECTION_REVERSE         ? Direction::kReverse
                   : m.direction() == v1::DIRECTION_TURN_IN_PLACE ? Direction::kTurnInPlace
                                                                  : Direction::kForward;
    t.points.push_back(
        {m.x(), m.y(), m.yaw(), m.kappa(), m.s(), m.v(), m.t(), m.omega(), d, m.roll(), m.pitch()});
  }
  return t;
}

Trajectory checkedTrajectory(const v1::Trajectory& msg, const std::string& field) {
  const int n = msg.points_size();
  if (n < 2 || n > kMaxClientTrajectoryPoints) {
    throw WireError(field + ".points", "must hold 2 to " + std::to_string(kMaxClientTrajectoryPoints) +
                                           " points, not " + std::to_string(n));
  }
  // Far beyond any map the server accepts (2^30 cells of at most 1000 m), yet far from overflow.
  constexpr double kMaxCoordinate = 1e12;
  for (int k = 0; k < n; ++k) {
    const auto& p = msg.points(k);
    const std::string at = field + ".points[" + std::to_string(k) + "]";
    for (const auto& [value, name] : {std::pair{p.x(), ".x"},
                                      {p.y(), ".y"},
                                      {p.yaw(), ".yaw"},
                                      {p.kappa(), ".kappa"},
                                      {p.s(), ".s"},
                                      {p.v(), ".v"},
                                      {p.t(), ".t"},
                                      {p.omega(), ".omega"},
                                      {p.roll(), ".roll"},
                                      {p.pitch(), ".pitch"}}) {
      (void)finite(value, at + name);
    }
    if (std::abs(p.x()) > kMaxCoordinate || std::abs(p.y()) > kMaxCoordinate)
      throw WireError(at, "lies farther from the frame's origin than any map");
    if (std::abs(p.v()) > kMaxStateSpeed)
      throw WireError(at + ".v",
                      "must be within +-" + std::to_string(static_cast<int>(kMaxStateSpeed)) + " m/s");
    if (k == 0) {
      // Where the trajectory starts along itself and in time: anything a plan could say.
      if (std::abs(p.s()) > 1e9 || std::abs(p.t()) > 1e9) throw WireError(at, "s and t must be within +-1e9");
      continue;
    }
    const auto& q = msg.points(k - 1);
    if (p.s() < q.s() || p.t() < q.t())
      throw WireError(at, "s and t must never decrease along the trajectory");
    // A step is a sample's worth of travel and time: re-timing and resampling it must stay small.
    if (std::hypot(p.x() - q.x(), p.y() - q.y()) > kMaxClientTrajectoryStepM ||
        p.s() - q.s() > kMaxClientTrajectoryStepM) {
      throw WireError(at, "lies more than " + std::to_string(static_cast<int>(kMaxClientTrajectoryStepM)) +
                              " m from the point before it");
    }
    if (p.t() - q.t() > kMaxClientTrajectoryStepS) {
      throw WireError(at, "lies more than " + std::to_string(static_cast<int>(kMaxClientTrajectoryStepS)) +
                              " s after the point before it");
    }
  }
  return fromMessage(msg);
}

const char* codeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK: return "OK";
    case grpc::StatusCode::CANCELLED: return "CANCELLED";
    case grpc::StatusCode::UNKNOWN: return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED: return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND: return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS: return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED: return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION: return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED: return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE: return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED: return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL: return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE: return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS: return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED: return "UNAUTHENTICATED";
    default: return "UNKNOWN";
  }
}

const char* routeName(v1::Route r) {
  switch (r) {
    case v1::ROUTE_FIRST_CYCLE: return "first_cycle";
    case v1::ROUTE_NEW_CHEAPER: return "new_cheaper";
    case v1::ROUTE_PREVIOUS_KEPT: return "previous_kept";
    case v1::ROUTE_PREVIOUS_REPAIRED: return "previous_repaired";
    case v1::ROUTE_NEW_AFTER_FAILED_REPAIR: return "new_after_failed_repair";
    case v1::ROUTE_NEW_BEYOND_DISTANCE: return "new_beyond_distance";
    case v1::ROUTE_NO_PATH: return "no_path";
    case v1::ROUTE_PREVIOUS_REJOINED: return "previous_rejoined";
    case v1::ROUTE_NEW_UNCOMPARED: return "new_uncompared";
    default: return "?";
  }
}

double checkedDeadlineMs(double value, const std::string& field) {
  if (!std::isfinite(value) || value < 0.0) throw WireError(field, "must be a finite number >= 0");
  if (value > kMaxDeadlineMs) {
    throw WireError(field, "must be at most " + std::to_string(static_cast<long>(kMaxDeadlineMs)) +
                               " ms (an hour), got " + std::to_string(value));
  }
  return value;
}

void requireOnMap(const Pose2& pose, const CostMap& map, const std::string& field) {
  if (!map.containsWorld(pose.x, pose.y)) {
    const auto& g = map.info();
    throw WireError(field, "(" + std::to_string(pose.x) + ", " + std::to_string(pose.y) +
                               ") is off the map [" + std::to_string(g.origin_x) + ", " +
                               std::to_string(g.origin_x + g.widthMetres()) + "] x [" +
                               std::to_string(g.origin_y) + ", " +
                               std::to_string(g.origin_y + g.heightMetres()) + "]");
  }
}

}  // namespace tseasl::api
