#pragma once
// Pure pursuit on a timed trajectory, within a robot's speed, acceleration, curvature and yaw-rate
// limits: the path tracker of the simulated robot and of the Warthog adapter's tracking mode. It
// follows the trajectory one motion segment at a time: forward and reverse stretches by pure
// pursuit (steering towards a point ahead along the way it drives), turns in place by a yaw-rate
// profile under max_yaw_rate and max_yaw_accel, stopping at every cusp before the next segment.

#include "tseasl/core/robot_model.hpp"
#include "tseasl/core/trajectory.hpp"

namespace tseasl {

struct VelocityCommand {
  double v = 0.0;      ///< m/s
  double omega = 0.0;  ///< rad/s, positive turning left
};

class PurePursuit {
 public:
  explicit PurePursuit(RobotModel robot) : robot_(std::move(robot)) {}
  /// Starts following `t` (empty: brake to a stop in a straight line).
  void follow(Trajectory t);
  /// Brakes to a stop while still steering along the trajectory it follows, as a local planner
  /// does when its guidance stops coming; the next follow() ends it.
  void brake() { braking_ = true; }
  /// The command for the next `dt` seconds from state `s` (speed signed, negative reversing): in a
  /// stretch that drives, the trajectory's speed at the robot (never faster than stopping at the
  /// stretch's end allows), reached within the acceleration limits, steering towards a point ahead
  /// (lookahead grows with speed); in a turn in place, at rest, the yaw rate of a turn that stops at
  /// the turn's end heading. A robot moving the other way than its stretch brakes first.
  [[nodiscard]] VelocityCommand command(const RobotState& s, double dt);
  /// Integrates one step of `dt` with command(): the unicycle model.
  [[nodiscard]] RobotState step(const RobotState& s, double dt);
  /// Distance (m) from the robot to the trajectory at the last command (0 without one).
  [[nodiscard]] double offTrack() const { return off_track_; }
  [[nodiscard]] const Trajectory& trajectory() const { return traj_; }

 private:
  [[nodiscard]] VelocityCommand driveCommand(const RobotState& s, const Trajectory::Projection& proj,
                                             const Trajectory::Segment& seg, double dt) const;
  [[nodiscard]] VelocityCommand turnCommand(const RobotState& s, const Trajectory::Projection& proj,
                                            const Trajectory::Segment& seg, double dt) const;

  RobotModel robot_;
  Trajectory traj_;
  std::size_t segment_ = 0;
  double off_track_ = 0.0;
  bool braking_ = false;
  double omega_ = 0.0;  ///< the last yaw rate commanded (turns in place ramp it)
};

/// The unicycle model: `s` driven by `cmd` for `dt` seconds (midpoint heading).
[[nodiscard]] RobotState integrateUnicycle(const RobotState& s, const VelocityCommand& cmd, double dt);

}  // namespace tseasl
