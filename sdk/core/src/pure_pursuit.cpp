#include "tseasl/core/pure_pursuit.hpp"

#include <algorithm>
#include <cmath>

namespace tseasl {

void PurePursuit::follow(Trajectory t) {
  traj_ = std::move(t);
  segment_ = 0;
  off_track_ = 0.0;
  braking_ = false;
}

namespace {
/// The signed speed after `dt` seconds of heading for `target` (>= 0) in direction `dir` (+1 / -1)
/// from `current`: a robot moving the other way brakes to rest first; speeding up is limited by
/// `accel`, slowing down by `decel`.
double towards(double current, double target, double dir, double accel, double decel, double dt) {
  const double along = dir * current;
  if (along < 0.0) return dir * std::min(0.0, along + decel * dt);
  const double dv = std::clamp(target - along, -decel * dt, accel * dt);
  return dir * std::max(0.0, along + dv);
}
}  // namespace

VelocityCommand PurePursuit::command(const RobotState& s, double dt) {
  VelocityCommand cmd;
  if (traj_.size() >= 2) {
    const auto proj = traj_.project(s.pose, segment_);
    segment_ = proj.segment;
    off_track_ = proj.distance;
    const Trajectory::Segment seg = traj_.forwardOnly()
                                        ? Trajectory::Segment{0, traj_.size() - 1, Direction::kForward}
                                        : traj_.segmentOf(proj.segment);
    cmd = seg.direction == Direction::kTurnInPlace ? turnCommand(s, proj, seg, dt)
                                                   : driveCommand(s, proj, seg, dt);
  } else {
    // Nothing to follow: brake in a straight line.
    cmd.v = towards(s.speed, 0.0, s.speed < 0.0 ? -1.0 : 1.0, robot_.max_accel, robot_.max_decel, dt);
  }
  omega_ = cmd.omega;
  return cmd;
}

VelocityCommand PurePursuit::driveCommand(const RobotState& s, const Trajectory::Projection& proj,
                                          const Trajectory::Segment& seg, double dt) const {
  const bool reverse = seg.direction == Direction::kReverse;
  const double dir = reverse ? -1.0 : 1.0;
  const double s_end = traj_.points[seg.last].s;
  const bool whole = seg.first == 0 && seg.last + 1 == traj_.size();
  const auto at = [&](double arc) {  // within this segment only
    if (whole) return traj_.interpolateAtArcLength(arc);
    const double clamped = std::min(arc, s_end);
    std::size_t k = std::max(seg.first, std::min(proj.segment, seg.last - 1));
    while (k + 1 < seg.last && traj_.points[k + 1].s < clamped) ++k;
    const double span = traj_.points[k + 1].s - traj_.points[k].s;
    return traj_.interpolate(k,
                             span > 0.0 ? std::clamp((clamped - traj_.points[k].s) / span, 0.0, 1.0) : 0.0);
  };
  const TrajectoryPoint here = at(proj.s);
  const double remaining = s_end - proj.s;
  const double speed = std::abs(s.speed);
  const double lookahead = std::max(0.8, 0.4 * speed);
  const TrajectoryPoint target = at(proj.s + lookahead);
  const double dx = target.x - s.pose.x;
  const double dy = target.y - s.pose.y;
  const double dist = std::max(0.3, std::hypot(dx, dy));
  // Steering in the frame of travel: backwards, the robot travels opposite to its heading.
  const double travel = s.pose.yaw + (reverse ? M_PI : 0.0);
  const double alpha = std::remainder(std::atan2(dy, dx) - travel, 2.0 * M_PI);
  const double kappa =
      std::clamp(2.0 * std::sin(alpha) / dist, -robot_.maxCurvature(), robot_.maxCurvature());
  // The fastest speed that still stops by the end.
  const double stopping = std::sqrt(2.0 * robot_.max_decel * std::max(0.0, remaining - 0.1));
  double v_ref = std::min(std::abs(here.v), stopping);
  if (remaining < 0.15 || braking_) {
    v_ref = 0.0;
  } else {
    // Never stall short of the end: at least a crawl that still stops there. (A stretch from a
    // cusp is timed from rest, and one shorter than half a metre never gets far above it: the
    // timed speed alone left a robot at rest at its start standing still.)
    v_ref = std::max(v_ref, std::min(0.2, stopping));
  }
  v_ref = std::min(v_ref, reverse ? robot_.reverseSpeedCap(kappa) : robot_.curvatureSpeedCap(kappa));
  VelocityCommand cmd;
  cmd.v = towards(s.speed, v_ref, dir, robot_.max_accel, robot_.max_decel, dt);
  cmd.omega = std::clamp(std::abs(cmd.v) * kappa, -robot_.max_yaw_rate, robot_.max_yaw_rate);
  return cmd;
}

VelocityCommand PurePursuit::turnCommand(const RobotState& s, const Trajectory::Projection& proj,
                                         const Trajectory::Segment& seg, double dt) const {
  VelocityCommand cmd;
  if (std::abs(s.speed) > 1e-6) {
    // A turn in place starts at rest.
    cmd.v = towards(s.speed, 0.0, s.speed < 0.0 ? -1.0 : 1.0, robot_.max_accel, robot_.max_decel, dt);
    return cmd;
  }
  // The angle left to turn, along the turn's steps from the robot's projection.
  double left = 0.0;
  for (std::size_t k = proj.segment; k < seg.last; ++k) {
    const double delta = std::abs(normalizeAngle(traj_.points[k + 1].yaw - traj_.points[k].yaw));
    left += k == proj.segment ? (1.0 - proj.fraction) * delta : delta;
  }
  const double sense =
      normalizeAngle(traj_.points[seg.last].yaw - traj_.points[seg.first].yaw) >= 0.0 ? 1.0 : -1.0;
  // The rate that still stops at the end under max_yaw_accel (at least a crawl until it is there).
  double rate = std::min(robot_.max_yaw_rate, std::sqrt(2.0 * robot_.max_yaw_accel * left));
  if (braking_ || left < 0.01) {
    rate = 0.0;
  } else {
    rate = std::max(rate, 0.1);
  }
  const double step = robot_.max_yaw_accel * dt;
  cmd.omega = std::clamp(sense * rate, omega_ - step, omega_ + step);
  // Never past the end in one step.
  if (std::abs(cmd.omega) * dt > left) cmd.omega = sense * left / dt;
  return cmd;
}

RobotState PurePursuit::step(const RobotState& s, double dt) {
  return integrateUnicycle(s, command(s, dt), dt);
}

RobotState integrateUnicycle(const RobotState& s, const VelocityCommand& cmd, double dt) {
  RobotState n = s;
  n.speed = cmd.v;
  const double mid_yaw = s.pose.yaw + 0.5 * cmd.omega * dt;
  n.pose.x += cmd.v * std::cos(mid_yaw) * dt;
  n.pose.y += cmd.v * std::sin(mid_yaw) * dt;
  n.pose.yaw = std::remainder(s.pose.yaw + cmd.omega * dt, 2.0 * M_PI);
  return n;
}

}  // namespace tseasl
