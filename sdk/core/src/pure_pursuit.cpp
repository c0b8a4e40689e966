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

VelocityCommand PurePursuit::command(const RobotState& s, double dt) {
  double v_ref = 0.0;
  double kappa = 0.0;
  if (traj_.size() >= 2) {
    const auto proj = traj_.project(s.pose.position(), segment_);
    segment_ = proj.segment;
    off_track_ = proj.distance;
    const TrajectoryPoint here = traj_.interpolateAtArcLength(proj.s);
    const double remaining = traj_.length() - proj.s;
    const double lookahead = std::max(0.8, 0.4 * s.speed);
    const TrajectoryPoint target = traj_.interpolateAtArcLength(proj.s + lookahead);
    const double dx = target.x - s.pose.x;
    const double dy = target.y - s.pose.y;
    const double dist = std::max(0.3, std::hypot(dx, dy));
    const double alpha = std::remainder(std::atan2(dy, dx) - s.pose.yaw, 2.0 * M_PI);
    kappa = std::clamp(2.0 * std::sin(alpha) / dist, -robot_.maxCurvature(), robot_.maxCurvature());
    v_ref = std::min(here.v, std::sqrt(2.0 * robot_.max_decel * std::max(0.0, remaining - 0.1)));
    if (remaining < 0.15 || braking_) {
      v_ref = 0.0;
    } else if (remaining > 0.5) {
      v_ref = std::max(v_ref, 0.2);  // never stall short of the end
    }
  }
  v_ref = std::min(v_ref, robot_.curvatureSpeedCap(kappa));
  const double dv = std::clamp(v_ref - s.speed, -robot_.max_decel * dt, robot_.max_accel * dt);
  VelocityCommand cmd;
  cmd.v = std::max(0.0, s.speed + dv);
  cmd.omega = std::clamp(cmd.v * kappa, -robot_.max_yaw_rate, robot_.max_yaw_rate);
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
