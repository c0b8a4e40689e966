// The path tracker of the simulated robot and of the adapter's tracking mode: it follows a timed
// trajectory within the robot's limits, and when told to brake it stops along the trajectory.

#include "tseasl/core/pure_pursuit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace tseasl {
namespace {

/// A left arc of `radius` metres through `angle` radians from the origin heading east, at `speed`.
Trajectory arc(double radius, double angle, double speed) {
  std::vector<TrajectoryPoint> pts;
  const int n = static_cast<int>(std::ceil(radius * angle / 0.1));
  for (int k = 0; k <= n; ++k) {
    const double a = angle * k / n;
    TrajectoryPoint p;
    p.x = radius * std::sin(a);
    p.y = radius * (1.0 - std::cos(a));
    p.yaw = a;
    p.kappa = 1.0 / radius;
    p.v = speed;
    pts.push_back(p);
  }
  Trajectory t(std::move(pts));
  t.recomputeArcLength();
  return t;
}

TEST(PurePursuit, FollowsAnArcAtItsSpeedWithinTheLimits) {
  const RobotModel robot = RobotModel::warthog();
  PurePursuit tracker(robot);
  tracker.follow(arc(10.0, std::numbers::pi / 2, 1.5));
  RobotState s{{0.0, 0.0, 0.0}, 0.0};
  double worst_off = 0.0;
  for (int k = 0; k < 100; ++k) {  // 5 s
    const RobotState next = tracker.step(s, 0.05);
    EXPECT_LE(next.speed - s.speed, robot.max_accel * 0.05 + 1e-9);
    s = next;
    worst_off = std::max(worst_off, tracker.offTrack());
  }
  EXPECT_NEAR(s.speed, 1.5, 1e-6);
  EXPECT_LT(worst_off, 0.1);
}

TEST(PurePursuit, BrakingKeepsToTheTrajectoryWhereFollowingNothingGoesStraight) {
  RobotModel robot = RobotModel::warthog();
  robot.max_decel = 1.0;  // 2 m to stop from 2 m/s, far enough to leave the arc going straight
  const Trajectory t = arc(4.0, std::numbers::pi, 2.0);
  const auto stop = [&](bool along) {
    PurePursuit tracker(robot);
    tracker.follow(t);
    RobotState s{{0.0, 0.0, 0.0}, 0.0};
    for (int k = 0; k < 60; ++k) s = tracker.step(s, 0.05);  // at speed on the arc
    EXPECT_GT(s.speed, 1.5);
    if (along) {
      tracker.brake();
    } else {
      tracker.follow({});
    }
    double slowest_decel = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 100 && s.speed > 0.0; ++k) {
      const RobotState next = tracker.step(s, 0.05);
      EXPECT_GE(next.speed, s.speed - robot.max_decel * 0.05 - 1e-9) << "within the braking limit";
      if (next.speed > 0.0) slowest_decel = std::min(slowest_decel, (s.speed - next.speed) / 0.05);
      s = next;
    }
    EXPECT_EQ(s.speed, 0.0);
    EXPECT_NEAR(slowest_decel, robot.max_decel, 1e-6) << "it brakes as hard as it may";
    return s.pose;
  };
  const auto off_arc = [](const Pose2& p) { return std::abs(std::hypot(p.x, p.y - 4.0) - 4.0); };
  const Pose2 along = stop(true);
  const Pose2 straight = stop(false);
  EXPECT_LT(off_arc(along), 0.1) << "braked along the arc";
  EXPECT_GT(off_arc(straight), 0.1) << "braked along its tangent";

  PurePursuit tracker(robot);
  tracker.follow(t);
  tracker.brake();
  tracker.follow(t);
  RobotState s{{0.0, 0.0, 0.0}, 0.0};
  for (int k = 0; k < 20; ++k) s = tracker.step(s, 0.05);
  EXPECT_GT(s.speed, 0.5) << "a new trajectory ends the braking";
}

}  // namespace
}  // namespace tseasl
