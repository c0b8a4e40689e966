#include "tseasl/core/evaluation.hpp"

#include "tseasl/core/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

namespace tseasl {

CollisionChecker::CollisionChecker(std::shared_ptr<const CostMap> map, const RobotModel& robot,
                                   UnknownCellPolicy policy, bool terrain_aware)
    : map_(std::move(map)),
      robot_(robot),
      policy_(policy),
      terrain_aware_(terrain_aware && map_->hasElevation()),
      padded_(shapeOf(robot.footprint, map_->resolution())),
      body_(robot.footprint_padding > 0.0 ? shapeOf(robot.bodyFootprint(), map_->resolution()) : padded_),
      turn_step_(kTurnSampleShift * map_->resolution() / std::max(1e-3, robot.circumscribedRadius())),
      padded_turning_(
          shapeOf(offsetConvexPolygon(robot.footprint, 0.5 * kTurnSampleShift * map_->resolution()),
                  map_->resolution())),
      body_turning_(
          shapeOf(offsetConvexPolygon(robot.bodyFootprint(), 0.5 * kTurnSampleShift * map_->resolution()),
                  map_->resolution())),
      distance_(map_, policy_,
                std::max({padded_.surely_free, body_.surely_free, padded_turning_.surely_free,
                          body_turning_.surely_free})) {}

CollisionChecker::Shape CollisionChecker::shapeOf(std::vector<Vec2> polygon, double resolution) {
  Shape shape;
  // Distances are measured between cell centres; a pose is anywhere inside its cell.
  RobotModel model;
  model.footprint = polygon;
  shape.surely_free = model.circumscribedRadius() + std::numbers::sqrt2 * resolution;
  shape.surely_colliding = model.inscribedRadius() - std::numbers::sqrt2 * 0.5 * resolution;
  // The cover: the bounding box split along its longer side into near-square pieces.
  if (!polygon.empty()) {
    double x0 = polygon.front().x(), x1 = x0, y0 = polygon.front().y(), y1 = y0;
    for (const auto& p : polygon) {
      x0 = std::min(x0, p.x());
      x1 = std::max(x1, p.x());
      y0 = std::min(y0, p.y());
      y1 = std::max(y1, p.y());
    }
    const bool along_x = x1 - x0 >= y1 - y0;
    const double length = along_x ? x1 - x0 : y1 - y0;
    const double width = along_x ? y1 - y0 : x1 - x0;
    const int pieces = std::clamp(static_cast<int>(std::ceil(length / std::max(width, 1e-6))), 1, 4);
    const double piece = length / pieces;
    shape.cover_radius = std::hypot(0.5 * piece, 0.5 * width);
    for (int k = 0; k < pieces; ++k) {
      const double along = (along_x ? x0 : y0) + (k + 0.5) * piece;
      const double across = along_x ? 0.5 * (y0 + y1) : 0.5 * (x0 + x1);
      shape.cover_centres.push_back(along_x ? Vec2(along, across) : Vec2(across, along));
    }
  }
  shape.polygon = std::move(polygon);
  return shape;
}

bool CollisionChecker::clearOfMapEdge(const CellIndex& c, double reach) const {
  const double r = map_->resolution();
  return c.i * r >= reach && c.j * r >= reach && (map_->width() - 1 - c.i) * r >= reach &&
         (map_->height() - 1 - c.j) * r >= reach;
}

bool CollisionChecker::coveredFree(const Shape& shape, const Pose2& pose) const {
  const double need = shape.cover_radius + std::numbers::sqrt2 * map_->resolution();  // as surely_free
  const double c = std::cos(pose.yaw);
  const double s = std::sin(pose.yaw);
  for (const auto& o : shape.cover_centres) {
    const CellIndex cell = map_->worldToCell(pose.x + c * o.x() - s * o.y(), pose.y + s * o.x() + c * o.y());
    // Cells beyond the map count as collisions: the circle must lie inside it.
    if (!clearOfMapEdge(cell, need) || static_cast<double>(distance_.at(cell.i, cell.j)) < need) return false;
  }
  return true;
}

double CollisionChecker::attitudeUseAt(const Pose2& pose) const {
  return attitudeUse(attitudeAt(*map_, pose, robot_), robot_);
}

bool CollisionChecker::inCollision(const Pose2& pose) const {
  return shapeInCollision(padded_, pose);
}

bool CollisionChecker::bodyInCollision(const Pose2& pose) const {
  return shapeInCollision(body_, pose);
}

bool CollisionChecker::turnInCollision(const Pose2& pose) const {
  return shapeInCollision(padded_turning_, pose);
}

bool CollisionChecker::bodyTurnInCollision(const Pose2& pose) const {
  return shapeInCollision(body_turning_, pose);
}

bool CollisionChecker::shapeInCollision(const Shape& shape, const Pose2& pose) const {
  const CellIndex c = map_->worldToCell(pose.x, pose.y);
  if (!map_->inBounds(c.i, c.j)) return true;
  const double d = distance_.at(c.i, c.j);
  if (d < shape.surely_colliding) return true;
  if (d >= shape.surely_free && clearOfMapEdge(c, shape.surely_free)) return false;
  if (shape.cover_centres.size() > 1 && coveredFree(shape, pose)) return false;
  const Vec2 centre = map_->cellCenter(c.i, c.j);
  // Visits the cells in place (no list to build) and stops at the first blocking one.
  return visitFootprintCells(shape.polygon, {pose.x - centre.x(), pose.y - centre.y(), pose.yaw},
                             map_->resolution(), [&](int di, int dj) {
                               const int i = c.i + di;
                               const int j = c.j + dj;
                               return !map_->inBounds(i, j) || blocking(i, j);
                             });
}

namespace {
/// The caps of curvature, direction and terrain cost (speedCaps without the attitude).
std::vector<double> motionCaps(const Trajectory& traj, const CollisionChecker& checker) {
  std::vector<double> caps;
  caps.reserve(traj.size());
  const auto& map = checker.map();
  const RobotModel& robot = checker.robot();
  for (const auto& p : traj.points) {
    if (p.direction == Direction::kTurnInPlace) {
      caps.push_back(0.0);
      continue;
    }
    const double cap = p.direction == Direction::kReverse ? robot.reverseSpeedCap(p.kappa)
                                                          : robot.curvatureSpeedCap(p.kappa);
    const CellIndex c = map.worldToCell(p.x, p.y);
    caps.push_back(
        map.inBounds(c.i, c.j) ? std::min(cap, robot.terrainSpeed(map.at(c.i, c.j), checker.policy())) : 0.0);
  }
  return caps;
}
}  // namespace

std::vector<double> speedCaps(const Trajectory& traj, const CollisionChecker& checker) {
  std::vector<double> caps = motionCaps(traj, checker);
  if (checker.terrainAware() && checker.map().hasElevation() && !caps.empty()) {
    AttitudeExit exit(checker.attitudeUseAt(traj.points.front().pose()));
    for (std::size_t k = 0; k < caps.size(); ++k) {
      const double use = checker.attitudeUseAt(traj.points[k].pose());
      (void)exit.blocked(use);  // advances the exit; only the cap matters here
      caps[k] = std::min(caps[k], speedCapForAttitudeUse(exit.capUse(use), checker.robot()));
    }
  }
  return caps;
}

namespace {

/// The acceleration and braking of the step from point k - 1 to k: the robot's limits, or on
/// slopes the worse of what the ground leaves at the two ends (`reverse`: the robot drives
/// backwards, so it climbs where the nose is down).
struct StepLimits {
  double accel;
  double decel;
  const RobotModel* slopes = nullptr;  ///< the robot whose slope limits apply, or none (flat)
  bool reverse = false;
  [[nodiscard]] SlopeLimits at(const std::vector<TrajectoryPoint>& pts, std::size_t k) const {
    if (slopes == nullptr) return {accel, decel};
    const auto limits = [&](const TrajectoryPoint& p) {
      return slopeLimits(climbAngle({p.roll, p.pitch, true}, reverse), *slopes);
    };
    const SlopeLimits a = limits(pts[k - 1]);
    const SlopeLimits b = limits(pts[k]);
    return {std::min(a.accel, b.accel), std::min(a.decel, b.decel)};
  }
};

/// The forward-backward profile over points first..last (one segment that drives), from v_start
/// to v_end, times from t0; speeds written unsigned. Returns the segment's duration.
double profileSegment(std::vector<TrajectoryPoint>& pts, std::size_t first, std::size_t last,
                      const std::vector<double>& caps, double v_start, double v_end, const StepLimits& step,
                      double t0) {
  const std::size_t n = last - first + 1;
  std::vector<double> v(n);
  v[0] = std::min(std::max(v_start, 0.0), caps[first]);
  for (std::size_t k = 1; k < n; ++k) {
    const double ds = std::max(0.0, pts[first + k].s - pts[first + k - 1].s);
    v[k] =
        std::min(caps[first + k], std::sqrt(v[k - 1] * v[k - 1] + 2.0 * step.at(pts, first + k).accel * ds));
  }
  v[n - 1] = std::min(v[n - 1], std::max(v_end, 0.0));
  for (std::size_t k = n - 1; k-- > 0;) {
    const double ds = std::max(0.0, pts[first + k + 1].s - pts[first + k].s);
    v[k] = std::min(v[k], std::sqrt(v[k + 1] * v[k + 1] + 2.0 * step.at(pts, first + k + 1).decel * ds));
  }
  double t = 0.0;
  pts[first].v = v[0];
  pts[first].t = t0;
  for (std::size_t k = 1; k < n; ++k) {
    const double ds = std::max(0.0, pts[first + k].s - pts[first + k - 1].s);
    const double mean = v[k] + v[k - 1];
    if (ds > 0.0) t += mean > 0.0 ? 2.0 * ds / mean : std::numeric_limits<double>::infinity();
    pts[first + k].v = v[k];
    pts[first + k].t = t0 + t;
  }
  return t;
}

/// Times a turn in place over points first..last by the robot's yaw-rate profile, from t0.
double profileTurn(std::vector<TrajectoryPoint>& pts, std::size_t first, std::size_t last,
                   const RobotModel& robot, double t0) {
  double total = 0.0;
  for (std::size_t k = first; k < last; ++k) total += std::abs(normalizeAngle(pts[k + 1].yaw - pts[k].yaw));
  const double sense = normalizeAngle(pts[last].yaw - pts[first].yaw) >= 0.0 ? 1.0 : -1.0;
  double turned = 0.0;
  for (std::size_t k = first; k <= last; ++k) {
    if (k > first) turned += std::abs(normalizeAngle(pts[k].yaw - pts[k - 1].yaw));
    const auto at = robot.turnInPlaceAt(total, turned);
    pts[k].v = 0.0;
    pts[k].omega = sense * at.omega;
    pts[k].t = t0 + at.t;
  }
  return robot.turnInPlaceDuration(total);
}

}  // namespace

double applyVelocityProfile(Trajectory& traj, const std::vector<double>& caps, double v_start, double v_end,
                            double accel, double decel) {
  if (traj.points.empty()) return 0.0;
  return profileSegment(traj.points, 0, traj.points.size() - 1, caps, v_start, v_end, {accel, decel}, 0.0);
}

double timeTrajectory(Trajectory& traj, const std::vector<double>& caps, double start_speed,
                      const RobotModel& robot, double* cost, bool on_slopes) {
  auto& pts = traj.points;
  if (pts.empty()) {
    if (cost != nullptr) *cost = 0.0;
    return 0.0;
  }
  if (traj.forwardOnly()) {
    // One segment: the profile from the robot's speed (at rest when it reverses now).
    const double t = profileSegment(pts, 0, pts.size() - 1, caps, std::max(0.0, start_speed), 0.0,
                                    {robot.max_accel, robot.max_decel, on_slopes ? &robot : nullptr}, 0.0);
    for (auto& p : pts) p.omega = p.kappa * p.v;
    if (cost != nullptr) *cost = t;
    return t;
  }
  double t = 0.0;
  double weighted = 0.0;
  bool first_segment = true;
  for (const auto& seg : traj.segments()) {
    double dt = 0.0;
    if (seg.direction == Direction::kTurnInPlace) {
      dt = profileTurn(pts, seg.first, seg.last, robot, t);
    } else {
      const bool reverse = seg.direction == Direction::kReverse;
      // The robot's speed carries into the first segment only when it already moves that way.
      const double carried = first_segment ? (reverse ? -start_speed : start_speed) : 0.0;
      dt = profileSegment(pts, seg.first, seg.last, caps, std::max(0.0, carried), 0.0,
                          {robot.max_accel, robot.max_decel, on_slopes ? &robot : nullptr, reverse}, t);
      for (std::size_t k = seg.first; k <= seg.last; ++k) {
        pts[k].omega = pts[k].kappa * pts[k].v;
        if (reverse && k > seg.first) pts[k].v = -pts[k].v;
      }
      if (reverse && first_segment) pts[seg.first].v = -pts[seg.first].v;
      if (reverse) weighted += (robot.reverse.cost_factor - 1.0) * dt;
    }
    t += dt;
    first_segment = false;
  }
  if (cost != nullptr) *cost = t + weighted;
  return t;
}

Trajectory densifyTurns(const Trajectory& path, double max_yaw_step) {
  if (path.forwardOnly() || !(max_yaw_step > 0.0)) return path;
  Trajectory out;
  out.points.reserve(path.size());
  for (std::size_t k = 0; k < path.size(); ++k) {
    if (k > 0 && path.points[k].direction == Direction::kTurnInPlace) {
      const double delta = normalizeAngle(path.points[k].yaw - path.points[k - 1].yaw);
      const int steps = static_cast<int>(std::ceil(std::abs(delta) / max_yaw_step));
      for (int i = 1; i < steps; ++i) {
        TrajectoryPoint q = path.points[k - 1];
        q.yaw = normalizeAngle(q.yaw + delta * i / steps);
        q.direction = Direction::kTurnInPlace;
        out.points.push_back(q);
      }
    }
    out.points.push_back(path.points[k]);
  }
  return out;
}

PathEvaluation evaluatePath(const Trajectory& path, double start_speed, const CollisionChecker& checker,
                            double max_sample_step) {
  PathEvaluation out;
  bool dense = true;
  for (std::size_t k = 1; k < path.size() && dense; ++k) {
    dense = path.points[k].s - path.points[k - 1].s <= max_sample_step + 1e-9;
  }
  out.trajectory = dense ? path : path.resampled(max_sample_step);
  // A turn in place sweeps the footprint round: checked at headings turnSampleStep() apart with
  // the footprint grown to cover what lies between.
  out.trajectory = densifyTurns(out.trajectory, checker.turnSampleStep());
  MarginExit margin(checker);
  for (std::size_t k = 0; k < out.trajectory.size(); ++k) {
    const bool turning = k > 0 && out.trajectory.points[k].direction == Direction::kTurnInPlace;
    const Pose2 pose = out.trajectory.points[k].pose();
    if (turning ? margin.blockedTurning(pose) : margin.blocked(pose)) {
      out.collision_free = false;
      out.first_collision = static_cast<int>(k);
      break;
    }
  }
  const CostMap& map = checker.map();
  std::vector<double> caps = motionCaps(out.trajectory, checker);
  if (map.hasElevation()) {
    out.attitude_limited = checker.terrainAware();
    std::optional<AttitudeExit> exit;
    for (std::size_t k = 0; k < out.trajectory.size(); ++k) {
      TrajectoryPoint& p = out.trajectory.points[k];
      const Attitude attitude = attitudeAt(map, p.pose(), checker.robot());
      p.roll = attitude.roll;
      p.pitch = attitude.pitch;
      out.max_abs_roll = std::max(out.max_abs_roll, std::abs(p.roll));
      out.max_abs_pitch = std::max(out.max_abs_pitch, std::abs(p.pitch));
      const double use = attitudeUse(attitude, checker.robot());
      if (!exit) exit.emplace(use);
      if (exit->blocked(use) && out.attitude_ok) {
        out.attitude_ok = false;
        out.first_attitude_violation = static_cast<int>(k);
      }
      // The attitude, computed once, also caps the speed.
      if (checker.terrainAware())
        caps[k] = std::min(caps[k], speedCapForAttitudeUse(exit->capUse(use), checker.robot()));
    }
    // A path that never gets back within the limits does not leave them.
    if (exit && exit->leaving() && out.attitude_ok) {
      out.attitude_ok = false;
      out.first_attitude_violation = 0;
    }
  }
  out.duration =
      timeTrajectory(out.trajectory, caps, start_speed, checker.robot(), &out.cost, checker.terrainAware());
  return out;
}

}  // namespace tseasl
