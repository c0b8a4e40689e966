// Trajectories that reverse and turn in place: motion segments, progress that never jumps across a
// cusp or skips a turn, timing from rest to rest per segment, the sweep check of turns, the MHD by
// distance travelled, the repair within one segment, and the follower.
#include "test_support.hpp"
#include "tseasl/core/evaluation.hpp"
#include "tseasl/core/mhd.hpp"
#include "tseasl/core/pure_pursuit.hpp"
#include "tseasl/core/trajectory_repair.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace tseasl {
namespace {

constexpr double kPi = std::numbers::pi;

/// Appends a straight stretch from the last point to (x, y), every 0.1 m, the body at `yaw`.
void driveTo(std::vector<TrajectoryPoint>& pts, double x, double y, double yaw, Direction d) {
  const TrajectoryPoint a = pts.back();
  const int n = static_cast<int>(std::ceil(std::hypot(x - a.x, y - a.y) / 0.1));
  for (int k = 1; k <= n; ++k) {
    TrajectoryPoint p;
    p.x = a.x + (x - a.x) * k / n;
    p.y = a.y + (y - a.y) * k / n;
    p.yaw = yaw;
    p.direction = d;
    pts.push_back(p);
  }
}
/// Appends a turn in place from the last point's heading by `angle`, every 0.05 rad.
void turnBy(std::vector<TrajectoryPoint>& pts, double angle) {
  const TrajectoryPoint a = pts.back();
  const int n = static_cast<int>(std::ceil(std::abs(angle) / 0.05));
  for (int k = 1; k <= n; ++k) {
    TrajectoryPoint p = a;
    p.yaw = normalizeAngle(a.yaw + angle * k / n);
    p.direction = Direction::kTurnInPlace;
    pts.push_back(p);
  }
}
/// A trajectory from (x, y) facing east, built by `steps` (calls of driveTo and turnBy).
template <class Steps>
Trajectory pathFrom(double x, double y, Direction first, Steps&& steps) {
  std::vector<TrajectoryPoint> pts(1);
  pts[0].x = x;
  pts[0].y = y;
  pts[0].direction = first;
  steps(pts);
  Trajectory t(std::move(pts));
  t.recomputeArcLength();
  t.recomputeCurvature();
  return t;
}

/// Forward 4 m east, back 2 m (facing east), a quarter turn left, 3 m north.
Trajectory pocketExit() {
  std::vector<TrajectoryPoint> pts(1);
  driveTo(pts, 4.0, 0.0, 0.0, Direction::kForward);
  driveTo(pts, 2.0, 0.0, 0.0, Direction::kReverse);
  turnBy(pts, kPi / 2);
  driveTo(pts, 2.0, 3.0, kPi / 2, Direction::kForward);
  Trajectory t(std::move(pts));
  t.recomputeArcLength();
  t.recomputeCurvature();
  return t;
}

TEST(SkidSteerTrajectory, SegmentsLengthsAndTurns) {
  const Trajectory t = pocketExit();
  const auto segs = t.segments();
  ASSERT_EQ(segs.size(), 4U);
  EXPECT_EQ(segs[0].direction, Direction::kForward);
  EXPECT_EQ(segs[1].direction, Direction::kReverse);
  EXPECT_EQ(segs[2].direction, Direction::kTurnInPlace);
  EXPECT_EQ(segs[3].direction, Direction::kForward);
  EXPECT_EQ(segs[0].last, segs[1].first) << "segments share their cusp point";
  EXPECT_NEAR(t.length(), 9.0, 1e-9) << "distance travelled; the turn adds none";
  EXPECT_NEAR(t.reverseLength(), 2.0, 1e-9);
  EXPECT_EQ(t.turnsInPlace(), 1);
  EXPECT_FALSE(t.forwardOnly());
  // A turn that changes its sense is two turns.
  std::vector<TrajectoryPoint> pts(1);
  turnBy(pts, 0.5);
  turnBy(pts, -0.5);
  EXPECT_EQ(Trajectory(pts).turnsInPlace(), 2);
}

TEST(SkidSteerTrajectory, ProgressNeverJumpsAcrossACuspOrSkipsATurn) {
  const Trajectory t = pocketExit();
  // The robot on the forward stretch at x = 2.5: the reverse stretch runs through the same place
  // but progress stays on the forward one.
  auto p = t.project({2.5, 0.0, 0.0}, 0);
  EXPECT_LT(p.segment, t.segments()[0].last);
  EXPECT_NEAR(p.s, 2.5, 1e-9);
  // At the cusp (within 0.15 m of its end, at rest) it moves on to the reverse stretch.
  p = t.project({3.9, 0.0, 0.0}, p.segment);
  EXPECT_GE(p.segment, t.segments()[1].first);
  // Backing up to x = 2.5: on the reverse stretch now, 4 + 1.5 m travelled.
  p = t.project({2.5, 0.0, 0.0}, p.segment);
  EXPECT_NEAR(p.s, 5.5, 1e-9);
  // At the end of the reverse stretch it is in the turn, and the heading tells how far it turned.
  p = t.project({2.0, 0.0, 0.0}, p.segment);
  const auto turn = t.segments()[2];
  EXPECT_GE(p.segment, turn.first);
  EXPECT_LT(p.segment, turn.last);
  p = t.project({2.0, 0.0, 0.8}, p.segment);
  const TrajectoryPoint at = t.interpolate(p.segment, p.fraction);
  EXPECT_NEAR(at.yaw, 0.8, 1e-6);
  // Trimmed there: the rest of the turn, then the stretch north.
  const Trajectory rest = t.trimmedAt(p);
  EXPECT_EQ(rest.points[1].direction, Direction::kTurnInPlace);
  EXPECT_NEAR(rest.front().yaw, 0.8, 1e-6);
  EXPECT_NEAR(rest.length(), 3.0, 1e-9);
  EXPECT_EQ(rest.turnsInPlace(), 1);
  // Before the robot has turned it does not skip to the stretch north, though it stands at its start.
  p = t.project({2.0, 0.0, 0.0}, turn.first);
  EXPECT_LT(p.segment, turn.last);
  // Turned (within 0.05 rad): on to the last stretch.
  p = t.project({2.0, 0.0, kPi / 2 - 0.03}, p.segment);
  EXPECT_GE(p.segment, t.segments()[3].first);
}

TEST(SkidSteerTrajectory, TimedFromRestToRestPerSegmentWithTheCostWeighted) {
  RobotModel robot = RobotModel::warthog();
  Trajectory t = pocketExit();
  const std::vector<double> caps(t.size(), 10.0);  // only the robot's limits
  double cost = 0.0;
  std::vector<double> reverse_caps;
  for (const auto& p : t.points) {
    reverse_caps.push_back(p.direction == Direction::kTurnInPlace ? 0.0
                           : p.direction == Direction::kReverse   ? robot.reverse.max_speed
                                                                  : robot.max_speed);
  }
  const double duration = timeTrajectory(t, reverse_caps, 0.0, robot, &cost);
  const auto segs = t.segments();
  for (std::size_t k = 1; k < segs.size(); ++k) {
    EXPECT_EQ(t.points[segs[k].first].v, 0.0) << "at rest at every cusp";
    EXPECT_EQ(t.points[segs[k].first].omega, 0.0);
  }
  for (std::size_t k = segs[1].first + 1; k < segs[1].last; ++k) {
    EXPECT_LT(t.points[k].v, 0.0) << "negative speed in reverse";
    EXPECT_GE(t.points[k].v, -robot.reverse.max_speed - 1e-9);
  }
  for (std::size_t k = segs[2].first + 1; k < segs[2].last; ++k) {
    EXPECT_EQ(t.points[k].v, 0.0);
    EXPECT_GT(t.points[k].omega, 0.0) << "turning left";
    EXPECT_LE(t.points[k].omega, robot.max_yaw_rate);
  }
  // The turn lasts as the robot model says; times never decrease.
  EXPECT_NEAR(t.points[segs[2].last].t - t.points[segs[2].first].t, robot.turnInPlaceDuration(kPi / 2), 1e-6);
  for (std::size_t k = 1; k < t.size(); ++k) EXPECT_GE(t.points[k].t, t.points[k - 1].t);
  EXPECT_NEAR(duration, t.duration(), 1e-12);
  // The cost weighs the reverse time twice.
  const double reverse_time = t.points[segs[1].last].t - t.points[segs[1].first].t;
  EXPECT_NEAR(cost, duration + (robot.reverse.cost_factor - 1.0) * reverse_time, 1e-9);
  (void)caps;
}

TEST(SkidSteerTrajectory, ATurnInPlaceFollowsTheTrapezoidOfItsLimits) {
  RobotModel robot = RobotModel::warthog();
  robot.max_yaw_rate = 1.0;
  robot.max_yaw_accel = 2.0;
  // 0.5 rad: rate 1 reached after 0.25 rad and 0.5 s, cruising 0, braking 0.5 s: 1.0 s.
  EXPECT_NEAR(robot.turnInPlaceDuration(0.5), 1.0, 1e-12);
  EXPECT_NEAR(robot.turnInPlaceDuration(3.0), 3.0 + 0.5, 1e-12);
  // A short turn never reaches the rate: a triangle.
  EXPECT_NEAR(robot.turnInPlaceDuration(0.125), 2.0 * std::sqrt(0.125 / 2.0), 1e-12);
  const auto mid = robot.turnInPlaceAt(3.0, 1.5);
  EXPECT_NEAR(mid.omega, 1.0, 1e-12);
  EXPECT_NEAR(mid.t, 1.75, 1e-12);
  EXPECT_NEAR(robot.turnInPlaceAt(3.0, 3.0).t, 3.5, 1e-12);
  EXPECT_NEAR(robot.turnInPlaceAt(3.0, 3.0).omega, 0.0, 1e-12);
}

TEST(SkidSteerTrajectory, EvaluationChecksTheSweepOfATurnNotJustItsEnds) {
  // A lethal cell the footprint's front-left corner (at atan(0.69 / 0.76) from the heading)
  // crosses when the body faces 45 degrees, but that neither end of a quarter turn touches.
  CostMap map = test::emptyMap(100, 100, 0.1);
  const Vec2 centre{5.0, 5.0};
  const RobotModel robot = RobotModel::warthog();
  const double corner = std::atan2(0.69, 0.76) + kPi / 4;
  const Vec2 tree = centre + 0.97 * Vec2{std::cos(corner), std::sin(corner)};
  test::fillBox(map, tree.x() - 0.04, tree.y() - 0.04, tree.x() + 0.04, tree.y() + 0.04, cost::kLethal);
  const auto m = std::make_shared<const CostMap>(map);
  const CollisionChecker checker(m, robot, UnknownCellPolicy{});
  ASSERT_FALSE(checker.inCollision({5.0, 5.0, 0.0}));
  ASSERT_FALSE(checker.inCollision({5.0, 5.0, kPi / 2}));
  ASSERT_TRUE(checker.inCollision({5.0, 5.0, kPi / 4}));
  std::vector<TrajectoryPoint> pts(1);
  pts[0].x = 5.0;
  pts[0].y = 5.0;
  TrajectoryPoint end = pts[0];
  end.yaw = kPi / 2;
  end.direction = Direction::kTurnInPlace;
  pts.push_back(end);
  const PathEvaluation e = evaluatePath(Trajectory(pts), 0.0, checker);
  EXPECT_FALSE(e.collision_free) << "the corner sweeps through the tree";
}

TEST(SkidSteerTrajectory, TheMhdMeasuresByDistanceTravelled) {
  const Trajectory t = pocketExit();
  EXPECT_EQ(directedMhd(t, t, 0.1), 0.0);
  // A turn in place where the other trajectory is adds nothing: the same positions.
  std::vector<TrajectoryPoint> pts(1);
  driveTo(pts, 4.0, 0.0, 0.0, Direction::kForward);
  Trajectory straight(pts);
  straight.recomputeArcLength();
  std::vector<TrajectoryPoint> with_turn = pts;
  turnBy(with_turn, kPi);
  Trajectory turned(with_turn);
  turned.recomputeArcLength();
  EXPECT_EQ(directedMhd(turned, straight, 0.1), 0.0);
  const Trajectory samples = turned.resampled(0.1, false);
  EXPECT_EQ(samples.size(), straight.resampled(0.1).size() + 1) << "the turn only as its last point";
}

TEST(SkidSteerRepair, RepairsTheOneSegmentThatCollidesAndKeepsTheRest) {
  // A reverse stretch 10 m back along y = 5, then forward north; a tree on the reverse stretch.
  CostMap map = test::emptyMap(200, 200, 0.2);
  test::fillBox(map, 19.6, 4.6, 20.4, 5.4, cost::kLethal);
  const auto m = std::make_shared<const CostMap>(map);
  const CollisionChecker checker(m, RobotModel::warthog(), UnknownCellPolicy{});
  const Trajectory ref = pathFrom(30.0, 5.0, Direction::kReverse, [](auto& pts) {
    driveTo(pts, 10.0, 5.0, 0.0, Direction::kReverse);
    turnBy(pts, kPi / 2);
    driveTo(pts, 10.0, 20.0, kPi / 2, Direction::kForward);
  });
  ASSERT_FALSE(evaluatePath(ref, 0.0, checker).collision_free);
  const RepairOutcome out = repairAlongReference(ref, checker, {}, {});
  ASSERT_TRUE(out.found) << out.cannot;
  const PathEvaluation e = evaluatePath(out.path, 0.0, checker);
  EXPECT_TRUE(e.collision_free);
  const auto segs = out.path.segments();
  ASSERT_EQ(segs.size(), 3U);
  EXPECT_EQ(segs[0].direction, Direction::kReverse) << "still backwards round the tree";
  EXPECT_EQ(segs[1].direction, Direction::kTurnInPlace);
  for (std::size_t k = segs[0].first + 1; k <= segs[0].last; ++k)
    EXPECT_LT(std::abs(normalizeAngle(out.path.points[k].yaw)), 0.6) << "the body keeps facing east";
  // The turn and the stretch north are kept point for point.
  EXPECT_NEAR(out.path.points[segs[1].first].x, 10.0, 1e-9);
  EXPECT_NEAR(out.path.back().y, 20.0, 1e-9);
  EXPECT_EQ(out.path.turnsInPlace(), 1);
}

TEST(SkidSteerRepair, SaysWhenTheCollisionIsInATurnOrOnBothSidesOfACusp) {
  CostMap map = test::emptyMap(200, 200, 0.2);
  // A tree the turn at (10, 5) sweeps into.
  test::fillBox(map, 10.7, 5.7, 10.9, 5.9, cost::kLethal);
  const auto turning = std::make_shared<const CostMap>(map);
  const CollisionChecker checker(turning, RobotModel::warthog(), UnknownCellPolicy{});
  const Trajectory turn = pathFrom(3.0, 5.0, Direction::kForward, [](auto& pts) {
    driveTo(pts, 10.0, 5.0, 0.0, Direction::kForward);
    turnBy(pts, kPi / 2);
    driveTo(pts, 10.0, 20.0, kPi / 2, Direction::kForward);
  });
  ASSERT_FALSE(evaluatePath(turn, 0.0, checker).collision_free);
  RepairOutcome out = repairAlongReference(turn, checker, {}, {});
  EXPECT_FALSE(out.found);
  EXPECT_NE(out.cannot.find("turn in place"), std::string::npos) << out.cannot;
  // Forward through a tree and back through it: the collision on both sides of the cusp.
  CostMap both = test::emptyMap(200, 200, 0.2);
  test::fillBox(both, 14.8, 4.8, 15.2, 5.2, cost::kLethal);
  const CollisionChecker both_checker(std::make_shared<const CostMap>(both), RobotModel::warthog(),
                                      UnknownCellPolicy{});
  const Trajectory there_and_back = pathFrom(3.0, 5.0, Direction::kForward, [](auto& pts) {
    driveTo(pts, 25.0, 5.0, 0.0, Direction::kForward);
    driveTo(pts, 5.0, 5.0, 0.0, Direction::kReverse);
  });
  out = repairAlongReference(there_and_back, both_checker, {}, {});
  EXPECT_FALSE(out.found);
  EXPECT_NE(out.cannot.find("both sides of a cusp"), std::string::npos) << out.cannot;
}

TEST(SkidSteerFollower, BacksUpAlongAReverseStretchThenTurnsInPlaceThenDrivesOn) {
  const RobotModel robot = RobotModel::warthog();
  std::vector<TrajectoryPoint> pts(1);
  pts[0].direction = Direction::kReverse;
  driveTo(pts, -3.0, 0.0, 0.0, Direction::kReverse);
  turnBy(pts, kPi / 2);
  driveTo(pts, -3.0, 4.0, kPi / 2, Direction::kForward);
  Trajectory t(std::move(pts));
  t.recomputeArcLength();
  t.recomputeCurvature();
  double cost = 0.0;
  const CollisionChecker free(std::make_shared<const CostMap>(test::emptyMap(100, 100, 0.2, -10, -10)), robot,
                              UnknownCellPolicy{});
  (void)timeTrajectory(t, speedCaps(t, free), 0.0, robot, &cost);
  PurePursuit tracker(robot);
  tracker.follow(t);
  RobotState s{{0.0, 0.0, 0.0}, 0.0};
  double most_negative = 0.0, worst_off = 0.0, fastest_turn = 0.0;
  bool turned_at_rest = false;
  for (int k = 0; k < 600; ++k) {  // 30 s
    const RobotState next = tracker.step(s, 0.05);
    most_negative = std::min(most_negative, next.speed);
    worst_off = std::max(worst_off, tracker.offTrack());
    const double dyaw = std::abs(normalizeAngle(next.pose.yaw - s.pose.yaw)) / 0.05;
    if (dyaw > 0.05 && std::abs(next.speed) < 1e-9) turned_at_rest = true;
    fastest_turn = std::max(fastest_turn, dyaw);
    s = next;
  }
  EXPECT_LT(most_negative, -0.5) << "it backed up";
  EXPECT_GE(most_negative, -robot.reverse.max_speed - 1e-9);
  EXPECT_TRUE(turned_at_rest) << "it turned in place";
  EXPECT_LE(fastest_turn, robot.max_yaw_rate + 1e-9);
  EXPECT_LT(worst_off, 0.2);
  EXPECT_NEAR(s.pose.x, -3.0, 0.2);
  EXPECT_NEAR(s.pose.y, 4.0, 0.3);
  EXPECT_NEAR(s.speed, 0.0, 1e-9);
}

/// A plan that backs up a hand's breadth before driving on (what a replanned trajectory from a
/// robot that has just stopped can start with): the follower at rest at its start must not wait
/// for a speed the short stretch never reaches. The timed speed at a cusp is 0 and the stretch is
/// too short to speed up much; before the fix the robot stood still forever.
TEST(SkidSteerFollower, DrivesAStretchShorterThanHalfAMetreFromRest) {
  const RobotModel robot = RobotModel::warthog();
  const CollisionChecker free(std::make_shared<const CostMap>(test::emptyMap(100, 100, 0.2, -10, -10)), robot,
                              UnknownCellPolicy{});
  for (const double back : {0.17, 0.3, 0.45}) {
    Trajectory t = pathFrom(0.0, 0.0, Direction::kReverse, [&](std::vector<TrajectoryPoint>& pts) {
      driveTo(pts, -back, 0.0, 0.0, Direction::kReverse);
      driveTo(pts, 3.0, 0.0, 0.0, Direction::kForward);
    });
    double cost = 0.0;
    (void)timeTrajectory(t, speedCaps(t, free), 0.0, robot, &cost);
    ASSERT_EQ(t.points.front().v, 0.0);
    PurePursuit tracker(robot);
    tracker.follow(t);
    // At rest a few centimetres ahead of the start, as a robot that braked for it stands.
    RobotState s{{0.03, 0.0, 0.0}, 0.0};
    double most_negative = 0.0;
    for (int k = 0; k < 400; ++k) {  // 20 s
      s = tracker.step(s, 0.05);
      most_negative = std::min(most_negative, s.speed);
    }
    EXPECT_LT(most_negative, -0.05) << back << " m: it backed up";
    EXPECT_NEAR(s.pose.x, 3.0, 0.2) << back << " m: it drove on to the end";
    EXPECT_NEAR(s.speed, 0.0, 1e-9);
  }
}

}  // namespace
}  // namespace tseasl
