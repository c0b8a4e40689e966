// Robot model, trajectories, velocity profiles, the MHD metric and the sides routes pass obstacles on.
#include "test_support.hpp"
#include "tseasl/core/evaluation.hpp"
#include "tseasl/core/homotopy.hpp"
#include "tseasl/core/mhd.hpp"
#include "tseasl/core/robot_model.hpp"
#include "tseasl/core/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace tseasl {
namespace {

TEST(RobotModel, WarthogRadiiAndValidation) {
  const RobotModel w = RobotModel::warthog();
  EXPECT_EQ(w.validate(), "");
  EXPECT_NEAR(w.inscribedRadius(), 0.69, 1e-12);
  EXPECT_NEAR(w.circumscribedRadius(), std::hypot(0.76, 0.69), 1e-12);
  RobotModel bad = w;
  bad.max_accel = -1.0;
  EXPECT_NE(bad.validate().find("max_accel"), std::string::npos);
  bad = w;
  bad.footprint = {{1, 1}, {2, 1}, {2, 2}};
  EXPECT_NE(bad.validate().find("origin"), std::string::npos);
}

TEST(RobotModel, TerrainSpeedFallsWithCostAndRespectsThePolicy) {
  const RobotModel w = RobotModel::warthog();
  const UnknownCellPolicy optimistic{};
  EXPECT_DOUBLE_EQ(w.terrainSpeed(0, optimistic), w.max_speed);
  EXPECT_DOUBLE_EQ(w.terrainSpeed(252, optimistic), w.min_terrain_speed);
  EXPECT_DOUBLE_EQ(w.terrainSpeed(cost::kLethal, optimistic), 0.0);
  EXPECT_DOUBLE_EQ(w.terrainSpeed(cost::kUnknown, optimistic), w.max_speed);
  EXPECT_DOUBLE_EQ(w.terrainSpeed(cost::kUnknown, {UnknownCellPolicy::Kind::kLethal, 0}), 0.0);
  for (int c = 1; c <= 252; ++c) {
    EXPECT_LE(w.terrainSpeed(static_cast<std::uint8_t>(c), optimistic),
              w.terrainSpeed(static_cast<std::uint8_t>(c - 1), optimistic));
  }
  EXPECT_NEAR(w.curvatureSpeedCap(0.5), std::sqrt(2.0), 1e-12);
  EXPECT_DOUBLE_EQ(w.curvatureSpeedCap(0.0), w.max_speed);
}

TEST(RobotModel, FootprintCellsCoverTheRotatedPolygon) {
  const RobotModel w = RobotModel::warthog();
  const double r = 0.1;
  for (const double yaw : {0.0, 0.3, std::numbers::pi / 4, 1.2}) {
    const auto cells = footprintCells(w.footprint, {0.0, 0.0, yaw}, r);
    // Every point of the polygon lies in a listed cell.
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> ux(-0.76, 0.76);
    std::uniform_real_distribution<double> uy(-0.69, 0.69);
    for (int k = 0; k < 2000; ++k) {
      const double bx = ux(rng);
      const double by = uy(rng);
      const double x = std::cos(yaw) * bx - std::sin(yaw) * by;
      const double y = std::sin(yaw) * bx + std::cos(yaw) * by;
      const CellIndex c{static_cast<int>(std::floor(x / r + 0.5)), static_cast<int>(std::floor(y / r + 0.5))};
      EXPECT_NE(std::find(cells.begin(), cells.end(), c), cells.end());
    }
    // And not much more than its area.
    EXPECT_LT(static_cast<double>(cells.size()) * r * r, 1.52 * 1.38 * 1.6);
  }
}

TEST(Trajectory, ArcLengthCurvatureAndResampling) {
  std::vector<Pose2> circle;
  const double radius = 4.0;
  for (int k = 0; k <= 200; ++k) {
    const double a = k * (std::numbers::pi / 2) / 200;
    circle.push_back({radius * std::sin(a), radius * (1 - std::cos(a)), a});
  }
  const Trajectory t = Trajectory::fromPoses(circle);
  EXPECT_NEAR(t.length(), radius * std::numbers::pi / 2, 1e-3);
  for (const auto& p : t.points) EXPECT_NEAR(p.kappa, 1.0 / radius, 1e-3);
  const Trajectory r = t.resampled(0.5);
  for (std::size_t k = 1; k + 1 < r.size(); ++k) EXPECT_NEAR(r.points[k].s - r.points[k - 1].s, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(r.back().s, t.length());
}

TEST(Trajectory, ProjectionIsMonotonicFromAHintAndTrimmingRestartsTime) {
  Trajectory t = Trajectory::fromPoses(
      {{0, 0, 0}, {10, 0, 0}, {10, 10, std::numbers::pi / 2}, {0, 10, std::numbers::pi}});
  for (std::size_t k = 0; k < t.size(); ++k) t.points[k].t = static_cast<double>(k);
  const auto p = t.project({5.0, 9.0, 0.0});
  EXPECT_EQ(p.segment, 2U);
  const auto from_start = t.project({5.0, 1.0, 0.0}, 0);
  EXPECT_EQ(from_start.segment, 0U);
  const auto later = t.project({5.0, 1.0, 0.0}, 1);
  EXPECT_GE(later.segment, 1U);
  const Trajectory cut = t.trimmedFrom(5.0);
  EXPECT_DOUBLE_EQ(cut.front().x, 5.0);
  EXPECT_DOUBLE_EQ(cut.front().s, 0.0);
  EXPECT_DOUBLE_EQ(cut.front().t, 0.0);
  EXPECT_DOUBLE_EQ(cut.length(), 25.0);
}

TEST(VelocityProfile, NeverExceedsAnyLimit) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> cap(0.2, 3.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Pose2> poses;
    for (int k = 0; k <= 300; ++k) poses.push_back({k * 0.1, 0.0, 0.0});
    Trajectory t = Trajectory::fromPoses(poses);
    std::vector<double> caps(t.size());
    for (auto& c : caps) c = cap(rng);
    const double accel = 0.5 + trial * 0.02;
    const double decel = 1.0 + trial * 0.01;
    const double v0 = trial % 3 == 0 ? 5.0 : 0.3;
    const double duration = applyVelocityProfile(t, caps, v0, 0.0, accel, decel);
    EXPECT_GT(duration, 0.0);
    EXPECT_DOUBLE_EQ(t.back().v, 0.0);
    for (std::size_t k = 0; k < t.size(); ++k) {
      EXPECT_LE(t.points[k].v, caps[k] + 1e-12);
      if (k == 0) continue;
      const double ds = t.points[k].s - t.points[k - 1].s;
      const double dv2 = t.points[k].v * t.points[k].v - t.points[k - 1].v * t.points[k - 1].v;
      EXPECT_LE(dv2, 2.0 * accel * ds + 1e-9);
      EXPECT_GE(dv2, -2.0 * decel * ds - 1e-9);
      EXPECT_GT(t.points[k].t, t.points[k - 1].t);
    }
  }
}

TEST(VelocityProfile, StraightRunHasTheTrapezoidDuration) {
  std::vector<Pose2> poses;
  for (int k = 0; k <= 1000; ++k) poses.push_back({k * 0.02, 0.0, 0.0});
  Trajectory t = Trajectory::fromPoses(poses);
  const std::vector<double> caps(t.size(), 2.0);
  const double d = applyVelocityProfile(t, caps, 0.0, 0.0, 1.0, 2.0);
  // 20 m: accelerate 2 m (2 s), cruise 17 m (8.5 s), brake 1 m (1 s).
  EXPECT_NEAR(d, 11.5, 1e-6);
}

TEST(Evaluation, FindsTheFirstCollidingSample) {
  CostMap map = test::emptyMap(200, 60, 0.1);
  test::fillBox(map, 12.0, 2.5, 12.4, 3.5, cost::kLethal);
  auto shared = std::make_shared<const CostMap>(map);
  const CollisionChecker checker(shared, RobotModel::warthog(), UnknownCellPolicy{});
  std::vector<Pose2> poses;
  for (int k = 0; k <= 170; ++k) poses.push_back({1.0 + k * 0.1, 3.0, 0.0});
  const PathEvaluation e = evaluatePath(Trajectory::fromPoses(poses), 0.0, checker);
  EXPECT_FALSE(e.collision_free);
  ASSERT_GE(e.first_collision, 0);
  const double x = e.trajectory.points[static_cast<std::size_t>(e.first_collision)].x;
  EXPECT_NEAR(x, 12.0 - 0.76, 0.15);
  std::vector<Pose2> clear;
  for (int k = 0; k <= 100; ++k) clear.push_back({1.0 + k * 0.1, 1.0, 0.0});
  EXPECT_TRUE(evaluatePath(Trajectory::fromPoses(clear), 0.0, checker).collision_free);
}

TEST(RobotModel, OffsetPolygonMovesEveryEdgeWhateverTheWinding) {
  const std::vector<Vec2> ccw{{1, 0}, {0, 1}, {-1, 0}, {0, -1}};  // a diamond
  const std::vector<Vec2> cw(ccw.rbegin(), ccw.rend());
  for (const auto* poly : {&ccw, &cw}) {
    const auto grown = offsetConvexPolygon(*poly, 0.1);
    for (std::size_t k = 0; k < poly->size(); ++k) {
      // Diamond vertices move along their diagonal by 0.1 / cos(45 deg).
      EXPECT_NEAR((grown[k] - (*poly)[k]).norm(), 0.1 * std::numbers::sqrt2, 1e-12);
      EXPECT_GT(grown[k].norm(), (*poly)[k].norm());
    }
    const auto back = offsetConvexPolygon(grown, -0.1);
    for (std::size_t k = 0; k < poly->size(); ++k) EXPECT_NEAR((back[k] - (*poly)[k]).norm(), 0.0, 1e-12);
  }
}

TEST(Evaluation, APathMayLeaveThePaddingItStartsInButNotReEnterIt) {
  // A tree 0.15 m beside the body: inside the 0.2 m padding, clear of the body.
  CostMap map = test::emptyMap(300, 200, 0.05);
  test::fillBox(map, 4.0, 4.84, 4.4, 5.2, cost::kLethal);  // the body's left side is at y = 4.69
  auto shared = std::make_shared<const CostMap>(map);
  RobotModel robot = RobotModel::warthog();
  robot.padFootprint(0.2);
  const CollisionChecker checker(shared, robot, UnknownCellPolicy{});
  const Pose2 start{4.2, 4.0, 0.0};
  EXPECT_TRUE(checker.inCollision(start));
  EXPECT_FALSE(checker.bodyInCollision(start));
  // Driving on, the robot leaves the margin: the path is usable.
  std::vector<Pose2> away;
  for (int k = 0; k <= 80; ++k) away.push_back({4.2 + k * 0.1, 4.0, 0.0});
  EXPECT_TRUE(evaluatePath(Trajectory::fromPoses(away), 0.0, checker).collision_free);
  // Coming back past the same tree after leaving the margin is a collision.
  std::vector<Pose2> back = away;
  for (int k = 1; k <= 80; ++k) back.push_back({12.2 - k * 0.1, 4.0, 0.0});
  const PathEvaluation e = evaluatePath(Trajectory::fromPoses(back), 0.0, checker);
  EXPECT_FALSE(e.collision_free);
  EXPECT_GT(e.first_collision, 81);
  // Without padding the same checks are the body's.
  const CollisionChecker bare(shared, RobotModel::warthog(), UnknownCellPolicy{});
  EXPECT_FALSE(bare.inCollision(start));
  EXPECT_TRUE(evaluatePath(Trajectory::fromPoses(back), 0.0, bare).collision_free);
}

TEST(Mhd, APieceOfThePreviousTrajectoryScoresExactlyZero) {
  std::vector<Pose2> poses;
  for (int k = 0; k <= 100; ++k) poses.push_back({k * 0.37, 2.0 * std::sin(k * 0.1), 0.0});
  const Trajectory prev = Trajectory::fromPoses(poses);
  const Trajectory piece = prev.trimmedFrom(7.3);
  EXPECT_EQ(directedMhd(piece, prev), 0.0);
  EXPECT_EQ(directedMhd(prev, prev), 0.0);
}

TEST(Mhd, GridIndexedDistancesEqualBruteForce) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Pose2> pa, pb;
    for (int k = 0; k < 60; ++k)
      pa.push_back({k * 0.7 + u(rng) * 0.05, std::sin(k * 0.2 + trial) * 5.0, 0.0});
    for (int k = 0; k < 40; ++k) pb.push_back({u(rng), u(rng), 0.0});  // a wild polyline
    const Trajectory a = Trajectory::fromPoses(pa);
    const Trajectory b = Trajectory::fromPoses(pb);
    const Trajectory samples = a.resampled(0.1);
    double brute = 0.0;
    for (const auto& p : samples.points) brute += distanceToPolyline(b, p.position());
    EXPECT_NEAR(directedMhd(a, b), brute / static_cast<double>(samples.size()), 1e-9);
  }
}

TEST(Mhd, KnownGeometricCases) {
  const Trajectory a = Trajectory::fromPoses({{0, 0, 0}, {10, 0, 0}});
  const Trajectory b = Trajectory::fromPoses({{0, 1.5, 0}, {10, 1.5, 0}});
  EXPECT_NEAR(directedMhd(a, b), 1.5, 1e-12);
  EXPECT_NEAR(symmetricMhd(a, b), 1.5, 1e-12);
  // A short piece of B near A: h(short, a) small, h(a, short) large.
  const Trajectory shortb = Trajectory::fromPoses({{0, 1, 0}, {2, 1, 0}});
  EXPECT_NEAR(directedMhd(shortb, a), 1.0, 1e-12);
  // h(a, shortb): points x in [0, 2] at distance 1; beyond, sqrt((x-2)^2 + 1). Mean over 101 samples.
  double sum = 0.0;
  for (int k = 0; k <= 100; ++k) {
    const double x = k * 0.1;
    sum += x <= 2.0 ? 1.0 : std::hypot(x - 2.0, 1.0);
  }
  EXPECT_NEAR(directedMhd(a, shortb), sum / 101.0, 1e-9);
  EXPECT_NEAR(symmetricMhd(a, shortb), sum / 101.0, 1e-9);
}

// A 40 m x 20 m map at 0.2 m with a disc of lethal cells (a tree) of `radius` at `centre`.
CostMap mapWithTree(const Vec2& centre, double radius) {
  GridInfo g;
  g.resolution = 0.2;
  g.width = 200;
  g.height = 100;
  CostMap map(g);
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      if ((map.cellCenter(i, j) - centre).norm() <= radius) map.set(i, j, cost::kLethal);
    }
  }
  return map;
}

Trajectory route(std::initializer_list<Vec2> corners) {
  std::vector<Pose2> poses;
  for (const Vec2& c : corners) poses.push_back({c.x(), c.y(), 0.0});
  return Trajectory::fromPoses(poses).resampled(0.2);
}

TEST(RouteSides, RoutesEitherSideOfATreePassItOnDifferentSides) {
  const CostMap map = mapWithTree({20.0, 10.0}, 0.5);
  const Trajectory above = route({{2, 10}, {15, 13}, {25, 13}, {38, 10}});
  // The previous route began behind where the robot is now: only its part from there counts.
  const Trajectory below = route({{-1, 10}, {2, 10}, {15, 7}, {25, 7}, {38, 10}});
  EXPECT_TRUE(passObstaclesOnDifferentSides(map, above, below, 0.8));
  EXPECT_TRUE(passObstaclesOnDifferentSides(map, below.trimmedFrom(3.0), above, 0.8));
  EXPECT_FALSE(passObstaclesOnDifferentSides(map, above, above, 0.8));
}

TEST(RouteSides, ADriftOnTheSameSideIsNoSideChange) {
  CostMap map = mapWithTree({20.0, 10.0}, 0.5);
  const Trajectory near = route({{2, 10}, {15, 12}, {25, 12}, {38, 10}});
  const Trajectory far = route({{2, 10}, {15, 15}, {25, 15}, {38, 10}});
  EXPECT_GT(directedMhd(far, near), 1.0);
  EXPECT_FALSE(passObstaclesOnDifferentSides(map, far, near, 0.8));
  // Unknown cells between them are no obstacle either.
  for (int j = 65; j < 70; ++j) {
    for (int i = 90; i < 110; ++i) map.set(i, j, cost::kUnknown);
  }
  EXPECT_FALSE(passObstaclesOnDifferentSides(map, far, near, 0.8));
  // A tree between them is.
  map.set(100, 68, cost::kLethal);
  EXPECT_TRUE(passObstaclesOnDifferentSides(map, far, near, 0.8));
}

TEST(RouteSides, ATreeARouteRunsIntoDoesNotCountWithinTheClearance) {
  const CostMap map = mapWithTree({20.0, 10.0}, 0.5);
  const Trajectory through = route({{2, 10}, {38, 10}});
  const Trajectory round = route({{2, 10}, {15, 13}, {25, 13}, {38, 10}});
  EXPECT_FALSE(passObstaclesOnDifferentSides(map, round, through, 0.8));
  EXPECT_TRUE(passObstaclesOnDifferentSides(map, round, through, 0.0));
}

TEST(RouteSides, CrossingRoutesCountTheLobeThatHoldsATree) {
  // a runs above b, crosses it at x = 20, then below: two lobes. A tree only in the second one.
  const Trajectory a = route({{2, 10}, {10, 13}, {20, 10}, {30, 7}, {38, 10}});
  const Trajectory b = route({{2, 10}, {10, 7}, {20, 10}, {30, 13}, {38, 10}});
  EXPECT_TRUE(passObstaclesOnDifferentSides(mapWithTree({30.0, 10.0}, 0.5), a, b, 0.8));
  EXPECT_TRUE(passObstaclesOnDifferentSides(mapWithTree({10.0, 10.0}, 0.5), a, b, 0.8));
  EXPECT_FALSE(passObstaclesOnDifferentSides(mapWithTree({30.0, 16.0}, 0.5), a, b, 0.8));
}

}  // namespace
}  // namespace tseasl
