// Planning on the ground's shape, with the plugins loaded from their .so files: KEASL holds every
// pose to the attitude limits and slows where the attitude asks, the 2D state lattice does not
// (or, with its slope cost, refuses what it cannot tell apart by heading), and maps without
// elevation (or with flat elevation) plan exactly as before.
#include "test_support.hpp"
#include "tseasl/core/evaluation.hpp"
#include "tseasl/core/forest.hpp"
#include "tseasl/core/terrain.hpp"
#include "tseasl/host/plugin_loader.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace tseasl {
namespace {

using plugin::PlanResult;

/// Flat low ground for y < 15 m, a slope of `degrees` rising towards +y up to y = 25 m, a flat
/// plateau beyond: crossing the band along the x axis is all roll, climbing it straight all pitch.
CostMap slopeBand(double degrees) {
  CostMap map = test::emptyMap(300, 200, 0.2);  // 60 m x 40 m
  std::vector<float> z(map.cells().size());
  const double g = std::tan(fromDegrees(degrees));
  for (int j = 0; j < map.height(); ++j) {
    for (int i = 0; i < map.width(); ++i) {
      const double y = map.cellCenter(i, j).y();
      z[map.index(i, j)] = static_cast<float>(100.0 + g * std::clamp(y - 15.0, 0.0, 10.0));
    }
  }
  map.setElevation(std::move(z));
  return map;
}

class TerrainPlanning : public ::testing::Test {
 protected:
  void SetUp() override {
    loader_ = std::make_unique<host::PluginLoader>(std::vector<std::filesystem::path>{test::pluginDir()});
  }
  std::shared_ptr<plugin::SearchContext> context(const std::string& type,
                                                 const plugin::ParameterMap& params = {}) {
    auto space = loader_->createSearchSpace(type);
    const auto st = space->configure(robot_, params);
    EXPECT_TRUE(st.ok()) << st.toString();
    return host::makeContext(space);
  }
  PlanResult plan(plugin::SearchContext& ctx, const std::shared_ptr<const CostMap>& map, const Pose2& start,
                  const Pose2& goal) {
    PlanResult r;
    const auto st = ctx.plan({map, {start, 0.0}, goal, false, {}}, {}, r);
    EXPECT_TRUE(st.ok()) << st.toString();
    return r;
  }
  /// The plan driven on the true ground under the robot's real limits.
  PathEvaluation onGround(const PlanResult& r, const std::shared_ptr<const CostMap>& map) const {
    return evaluatePath(r.trajectory, 0.0, CollisionChecker(map, robot_, UnknownCellPolicy{}, true));
  }
  RobotModel robot_ = RobotModel::warthog();
  std::unique_ptr<host::PluginLoader> loader_;
};

TEST_F(TerrainPlanning, KeaslCrossesASideSlopeWithinItsLimitsWhereThe2DLatticeRollsBeyondThem) {
  // A 24-degree band: straight up it is 24 degrees of pitch (the limit is 25), along it 24 of roll
  // (the limit is 20). The straight line from start to goal crosses it at 22 degrees to the
  // contour: 22 degrees of roll.
  const auto map = std::make_shared<const CostMap>(slopeBand(24.0));
  const Pose2 start{5.0, 10.0, 0.0};
  const Pose2 goal{55.0, 30.0, 0.0};
  const PlanResult keasl = plan(*context("keasl"), map, start, goal);
  ASSERT_TRUE(keasl.found);
  const PathEvaluation k = onGround(keasl, map);
  EXPECT_TRUE(k.attitude_ok) << "roll " << toDegrees(k.max_abs_roll) << " pitch "
                             << toDegrees(k.max_abs_pitch);
  EXPECT_LE(k.max_abs_roll, robot_.terrain.max_roll);
  EXPECT_LE(k.max_abs_pitch, robot_.terrain.max_pitch);
  EXPECT_GT(toDegrees(k.max_abs_pitch), 10.0) << "it climbs the band";
  // The plan carries its attitude, and its speeds keep to the attitude's limit.
  double planned_max_pitch = 0.0;
  for (const auto& p : keasl.trajectory.points) {
    planned_max_pitch = std::max(planned_max_pitch, std::abs(p.pitch));
    EXPECT_LE(std::abs(p.v), attitudeSpeedCap({p.roll, p.pitch, true}, robot_) + 1e-6);
  }
  EXPECT_NEAR(planned_max_pitch, k.max_abs_pitch, 1e-9);

  // The 2D lattice without a slope cost drives straight across: beyond the roll limit.
  const PlanResult flat2d = plan(*context("state_lattice", {{"slope_cost", false}}), map, start, goal);
  ASSERT_TRUE(flat2d.found);
  const PathEvaluation l = onGround(flat2d, map);
  EXPECT_FALSE(l.attitude_ok);
  EXPECT_GT(l.max_abs_roll, robot_.terrain.max_roll);
  EXPECT_LT(flat2d.trajectory.length(), keasl.trajectory.length()) << "the straighter line";
  // So does KEASL told to plan in 2D.
  const PlanResult keasl2d = plan(*context("keasl", {{"terrain_aware", false}}), map, start, goal);
  ASSERT_TRUE(keasl2d.found);
  EXPECT_FALSE(onGround(keasl2d, map).attitude_ok);
  // With its slope cost the lattice cannot tell the safe heading from the unsafe one: a band
  // steeper than min(max_roll, max_pitch) is lethal at every heading.
  const PlanResult sloped = plan(*context("state_lattice"), map, start, goal);
  EXPECT_FALSE(sloped.found);
  EXPECT_TRUE(sloped.no_path);
}

TEST_F(TerrainPlanning, TheSlopeCostSteersThe2DLatticeRoundAHillItWouldDriveOver) {
  // A steep knoll (a 30-degree cone, 3.5 m high) on the straight line between start and goal.
  CostMap knoll = test::emptyMap(300, 150, 0.2);
  std::vector<float> z(knoll.cells().size());
  for (int j = 0; j < knoll.height(); ++j) {
    for (int i = 0; i < knoll.width(); ++i) {
      const double r = (knoll.cellCenter(i, j) - Vec2(30.0, 15.0)).norm();
      z[knoll.index(i, j)] = static_cast<float>(std::max(0.0, 3.5 - r * std::tan(fromDegrees(30.0))));
    }
  }
  knoll.setElevation(std::move(z));
  const auto map = std::make_shared<const CostMap>(knoll);
  const Pose2 start{5.0, 15.0, 0.0};
  const Pose2 goal{55.0, 15.0, 0.0};
  const PlanResult over = plan(*context("state_lattice", {{"slope_cost", false}}), map, start, goal);
  ASSERT_TRUE(over.found);
  EXPECT_FALSE(onGround(over, map).attitude_ok) << "straight over the knoll";
  const PlanResult around = plan(*context("state_lattice"), map, start, goal);
  ASSERT_TRUE(around.found);
  EXPECT_TRUE(onGround(around, map).attitude_ok);
  const PlanResult keasl = plan(*context("keasl"), map, start, goal);
  ASSERT_TRUE(keasl.found);
  EXPECT_TRUE(onGround(keasl, map).attitude_ok);
}

TEST_F(TerrainPlanning, KeaslPlansARobotStandingBeyondItsPlanningMarginOffTheSlope) {
  // A 19-degree band: along it the roll is 19 degrees, within the robot's limit (20) but beyond the
  // 17.9 KEASL plans with (attitude_margin 0.9), as where a robot slipped or was driven. The plan
  // leaves it (the leading poses may, going no deeper), then keeps to the margin; before, its own
  // evaluation refused the path with an INTERNAL error.
  const auto map = std::make_shared<const CostMap>(slopeBand(19.0));
  auto ctx = context("keasl");
  for (const Pose2& start : {Pose2{10.0, 20.0, 0.0}, Pose2{10.0, 20.0, std::numbers::pi}}) {
    const Pose2 goal{50.0, 32.0, 0.0};
    PlanResult r;
    const auto st = ctx->plan({map, {start, 0.0}, goal, false, {}}, {}, r);
    ASSERT_TRUE(st.ok()) << st.toString();
    ASSERT_TRUE(r.found);
    RobotModel planning = robot_;
    planning.terrain.max_roll = std::asin(0.9 * std::sin(robot_.terrain.max_roll));
    planning.terrain.max_pitch = std::atan(0.9 * std::tan(robot_.terrain.max_pitch));
    const CollisionChecker margin(map, planning, UnknownCellPolicy{}, true);
    const double start_use = margin.attitudeUseAt(r.trajectory.points.front().pose());
    ASSERT_GT(start_use, 1.01) << "the robot stands beyond the planning limits";
    bool left = false;
    for (const auto& p : r.trajectory.points) {
      const double use = margin.attitudeUseAt(p.pose());
      left = left || use <= 1.0;
      EXPECT_LE(use, left ? 1.0 : start_use + AttitudeExit::kDeeper) << p.x << ", " << p.y;
    }
    EXPECT_TRUE(left);
    // Within the robot's own limits all the way.
    EXPECT_TRUE(onGround(r, map).attitude_ok);
  }
}

TEST_F(TerrainPlanning, KeaslSlowsOnASlopeAndTimesItsEdgesUnderTheAttitudesSpeedLimit) {
  // A uniform 18-degree slope rising towards +x: climbed straight, the attitude uses 0.7 of the
  // pitch limit, so the speed limit there is below max_speed; on the same map without elevation
  // the plan is faster.
  CostMap hill = test::emptyMap(250, 100, 0.2);
  std::vector<float> z(hill.cells().size());
  for (int j = 0; j < hill.height(); ++j)
    for (int i = 0; i < hill.width(); ++i)
      z[hill.index(i, j)] = static_cast<float>(std::tan(fromDegrees(18.0)) * hill.cellCenter(i, j).x());
  CostMap flat = hill;
  hill.setElevation(std::move(z));
  auto ctx = context("keasl");
  const Pose2 start{5.0, 10.0, 0.0};
  const Pose2 goal{45.0, 10.0, 0.0};
  const PlanResult up = plan(*ctx, std::make_shared<const CostMap>(hill), start, goal);
  const PlanResult level = plan(*ctx, std::make_shared<const CostMap>(flat), start, goal);
  ASSERT_TRUE(up.found);
  ASSERT_TRUE(level.found);
  // Straight up the limit would be this; it may do better by climbing at an angle (less pitch,
  // some roll), as it does. Every point keeps to the limit of its own attitude.
  ASSERT_LT(attitudeSpeedCap({0.0, -fromDegrees(18.0), true}, robot_), robot_.max_speed - 0.2);
  double top = 0.0;
  for (const auto& p : up.trajectory.points) {
    top = std::max(top, p.v);
    EXPECT_LE(p.v, attitudeSpeedCap({p.roll, p.pitch, true}, robot_) + 1e-6);
    EXPECT_GT(std::abs(p.pitch), fromDegrees(8.0)) << "on the slope everywhere";
  }
  EXPECT_LT(top, robot_.max_speed - 0.2);
  EXPECT_GT(up.trajectory.duration(), level.trajectory.duration() * 1.05);
  // The cost it searched with is the duration its trajectory is timed with (within the pairwise
  // timing's overestimate).
  EXPECT_NEAR(up.cost, up.trajectory.duration(), 0.03 * up.trajectory.duration());
}

TEST_F(TerrainPlanning, FlatElevationPlansExactlyAsNoElevation) {
  ForestOptions o;
  o.width_m = 50;
  o.height_m = 50;
  o.seed = 5;
  o.keep_clear = {{5, 5, 3}, {45, 44, 3}};
  const CostMap forest = generateForest(o);
  CostMap level = forest;
  level.setElevation(std::vector<float>(level.cells().size(), 250.0F));
  for (const char* type : {"keasl", "state_lattice"}) {
    SCOPED_TRACE(type);
    auto ctx = context(type);
    const PlanResult a = plan(*ctx, std::make_shared<const CostMap>(forest), {5, 5, 0.3}, {45, 44, 0});
    const PlanResult b = plan(*ctx, std::make_shared<const CostMap>(level), {5, 5, 0.3}, {45, 44, 0});
    ASSERT_TRUE(a.found);
    ASSERT_TRUE(b.found);
    ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
    for (std::size_t k = 0; k < a.trajectory.size(); ++k) {
      EXPECT_EQ(a.trajectory.points[k].x, b.trajectory.points[k].x);
      EXPECT_EQ(a.trajectory.points[k].y, b.trajectory.points[k].y);
      EXPECT_NEAR(a.trajectory.points[k].v, b.trajectory.points[k].v, 1e-12);
      EXPECT_EQ(b.trajectory.points[k].roll, 0.0);
    }
    EXPECT_EQ(a.cost, b.cost);
  }
}

TEST_F(TerrainPlanning, EveryPoseOfKeaslsPlansOnRealLidarTerrainIsWithinTheLimits) {
  // The Slovenian lidar tile (rolling hills, gullies and track banks), 60 m x 60 m of it.
  const ElevationGrid tile = loadElevation(test::sharedData("terrain/slovenia_hills.yaml"));
  CostMap map = test::emptyMap(300, 300, 0.2, 60.0, 60.0);
  setElevationFrom(map, tile);
  const auto shared = std::make_shared<const CostMap>(map);
  auto ctx = context("keasl");
  const CollisionChecker truth(shared, robot_, UnknownCellPolicy{}, true);
  int planned = 0;
  for (const auto& [start, goal] : {std::pair{Pose2{65, 65, 0.8}, Pose2{112, 112, 0.8}},
                                    std::pair{Pose2{65, 112, -0.8}, Pose2{112, 65, -0.8}},
                                    std::pair{Pose2{88, 64, 1.57}, Pose2{88, 114, 1.57}}}) {
    if (truth.attitudeBlocked(start) || truth.attitudeBlocked(goal)) continue;
    const PlanResult r = plan(*ctx, shared, start, goal);
    if (!r.found) continue;
    ++planned;
    for (const auto& p : r.trajectory.points) {
      ASSERT_LE(truth.attitudeUseAt(p.pose()), 1.0) << "at (" << p.x << ", " << p.y << ")";
    }
  }
  EXPECT_GE(planned, 2);
}

}  // namespace
}  // namespace tseasl
