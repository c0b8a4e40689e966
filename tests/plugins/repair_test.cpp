// The repair of the previous trajectory (the t_prev' optimizer) in both lattice search spaces,
// loaded from their .so, and the blue route of the paper through the real tseasl_alpha arbiter.
#include "test_support.hpp"
#include "tseasl/core/evaluation.hpp"
#include "tseasl/host/plugin_loader.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace tseasl {
namespace {

using plugin::Route;

class Repair : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    loader_ = std::make_unique<host::PluginLoader>(std::vector<std::filesystem::path>{test::pluginDir()});
    auto space = loader_->createSearchSpace(GetParam());
    ASSERT_TRUE(space->configure(RobotModel::warthog(), {}).ok());
    search_ = host::makeContext(space);
  }
  /// The search space's own plan (t_now) from (3, 10) to (x, 10), heading east at 1 m/s.
  plugin::PlanResult planFrom3To(const std::shared_ptr<const CostMap>& map, double x) {
    plugin::PlanResult plan;
    const auto st = search_->plan({map, {{3.0, 10.0, 0.0}, 1.0}, {x, 10.0, 0.0}, false, {}}, {}, plan);
    EXPECT_TRUE(st.ok()) << st.toString();
    return plan;
  }
  std::unique_ptr<host::PluginLoader> loader_;
  std::shared_ptr<plugin::SearchContext> search_;
};

plugin::RepairRequest request(std::shared_ptr<const CostMap> map, Trajectory reference, double start_speed,
                              const RepairOptions& options = {}) {
  plugin::RepairRequest r;
  r.map = std::move(map);
  r.reference = std::move(reference);
  r.start_speed = start_speed;
  r.options = options;
  return r;
}

Trajectory straight(double x0, double x1, double y) {
  std::vector<Pose2> poses;
  for (double x = x0; x <= x1 + 1e-9; x += 0.1) poses.push_back({x, y, 0.0});
  return Trajectory::fromPoses(poses);
}

TEST_P(Repair, BendsAroundANewObstacleAndLeavesTheRestInPlace) {
  CostMap map = test::emptyMap(200, 100, 0.2);  // 40 m x 20 m
  test::fillBox(map, 19.7, 9.7, 20.3, 10.3, cost::kLethal);
  auto shared = std::make_shared<const CostMap>(map);
  const Trajectory reference = straight(3.0, 37.0, 10.0);
  PathEvaluation before;
  ASSERT_TRUE(search_->evaluate({shared, reference, 1.0}, before).ok());
  ASSERT_FALSE(before.collision_free);
  plugin::PlanResult r;
  ASSERT_TRUE(search_->repair(request(shared, reference, 1.0), {}, r).ok());
  ASSERT_TRUE(r.found);
  const Trajectory& t = r.trajectory;
  EXPECT_NEAR(t.front().x, 3.0, 1e-9);
  EXPECT_NEAR(t.front().y, 10.0, 1e-9);
  EXPECT_NEAR(t.back().x, 37.0, 1e-6);
  EXPECT_NEAR(t.back().y, 10.0, 1e-6);
  const CollisionChecker checker(shared, RobotModel::warthog(), UnknownCellPolicy{});
  double max_offset = 0.0;
  for (const auto& p : t.points) {
    EXPECT_FALSE(checker.inCollision(p.pose()));
    EXPECT_LE(std::abs(p.kappa), 0.5 * 1.1);
    max_offset = std::max(max_offset, std::abs(p.y - 10.0));
    if (std::abs(p.x - 20.0) > 10.0) {
      EXPECT_NEAR(p.y, 10.0, 1e-6) << "x = " << p.x;  // away from the obstacle: unchanged
    }
  }
  EXPECT_GT(max_offset, 0.9);   // it did go around
  EXPECT_LT(max_offset, 3.01);  // within the lateral range
  EXPECT_NEAR(r.cost, t.duration(), 1e-9);
  // A path through a lethal cell is impassable; the detour is slower than the straight line was.
  EXPECT_TRUE(std::isinf(before.duration));
  PathEvaluation open;
  ASSERT_TRUE(
      search_
          ->evaluate({std::make_shared<const CostMap>(test::emptyMap(200, 100, 0.2)), reference, 1.0}, open)
          .ok());
  EXPECT_GT(r.cost, open.duration);
  EXPECT_LT(r.cost, open.duration * 1.1);
}

TEST_P(Repair, SearchesOnlyTheWindowAroundTheCollisionAndKeepsTheRest) {
  CostMap map = test::emptyMap(200, 100, 0.2);
  test::fillBox(map, 19.7, 9.7, 20.3, 10.3, cost::kLethal);
  auto shared = std::make_shared<const CostMap>(map);
  const Trajectory reference = straight(3.0, 37.0, 10.0);
  RepairOptions near;
  near.rejoin_distance = 4.0;
  RepairOptions whole;
  whole.rejoin_distance = 500.0;
  plugin::PlanResult a, b;
  ASSERT_TRUE(search_->repair(request(shared, reference, 1.0, near), {}, a).ok());
  ASSERT_TRUE(search_->repair(request(shared, reference, 1.0, whole), {}, b).ok());
  ASSERT_TRUE(a.found);
  ASSERT_TRUE(b.found);
  // The reference collides for x in ~[18.9, 21.1] (the footprint reaches 0.76 m ahead and
  // behind): before 18.9 - 12 (approach_distance) and after 21.1 + 4 it is kept as it was.
  for (const auto& p : a.trajectory.points) {
    if (p.x > 25.6 || p.x < 6.6) {
      EXPECT_NEAR(p.y, 10.0, 1e-9) << "x = " << p.x;
    }
  }
  EXPECT_NEAR(a.trajectory.back().x, 37.0, 1e-6);
  EXPECT_NEAR(a.cost, b.cost, 0.02 * b.cost);
}

TEST_P(Repair, FailsWhenNoLateralShiftGetsThrough) {
  CostMap map = test::emptyMap(200, 100, 0.2);
  test::fillBox(map, 19.0, 0.0, 21.0, 20.0, cost::kLethal);  // a wall across the map
  auto shared = std::make_shared<const CostMap>(map);
  plugin::PlanResult r;
  ASSERT_TRUE(search_->repair(request(shared, straight(3.0, 37.0, 10.0), 0.0), {}, r).ok());
  EXPECT_FALSE(r.found);
  EXPECT_TRUE(r.no_path);
}

// A wall across the map with a gap 14 m aside: beyond the lateral lattice's reach. The search
// space's own plan through the gap is joined back to the reference past the wall.
TEST_P(Repair, JoinsTheNewPlansWayRoundBackToTheReference) {
  CostMap map = test::emptyMap(300, 150, 0.2);  // 60 m x 30 m
  test::fillBox(map, 19.0, 0.0, 21.0, 30.0, cost::kLethal);
  test::fillBox(map, 19.0, 21.0, 21.0, 28.0, cost::kFree);
  auto shared = std::make_shared<const CostMap>(map);
  const Trajectory reference = straight(3.0, 57.0, 10.0);
  const plugin::PlanResult plan = planFrom3To(shared, 57.0);
  ASSERT_TRUE(plan.found);
  plugin::RepairRequest req = request(shared, reference, 1.0);
  req.detour = plan.trajectory;
  plugin::PlanResult r;
  ASSERT_TRUE(search_->repair(req, {}, r).ok());
  ASSERT_TRUE(r.found);
  EXPECT_TRUE(r.via_detour);
  const Trajectory& t = r.trajectory;
  EXPECT_NEAR(t.front().x, plan.trajectory.front().x, 1e-6);  // where the new plan starts
  EXPECT_NEAR(t.front().y, plan.trajectory.front().y, 1e-6);
  EXPECT_NEAR(t.back().x, 57.0, 1e-6);
  EXPECT_NEAR(t.back().y, 10.0, 1e-6);
  const CollisionChecker checker(shared, RobotModel::warthog(), UnknownCellPolicy{});
  bool through_gap = false;
  double rejoined_at = 1e9;  // x from which the result is the reference again
  for (const auto& p : t.points) {
    EXPECT_FALSE(checker.inCollision(p.pose())) << p.x << ", " << p.y;
    EXPECT_LE(std::abs(p.kappa), 0.5 * 1.1) << p.x << ", " << p.y;
    through_gap = through_gap || (p.x > 19.0 && p.x < 21.0 && p.y > 21.0);
    if (std::abs(p.y - 10.0) > 1e-9)
      rejoined_at = 1e9;
    else if (rejoined_at > 1e8 && p.x > 21.0)
      rejoined_at = p.x;
  }
  EXPECT_TRUE(through_gap);
  // Back on the reference within detour_rejoin_distance (30 m) of its last collision (x ~ 21.9),
  // where the new plan itself, heading straight for the goal, is still off it.
  EXPECT_LT(rejoined_at, 21.9 + 30.0 + 1.0);
  const double plan_y_there =
      plan.trajectory.interpolateAtArcLength(plan.trajectory.project({rejoined_at, 10.0, 0.0}).s).y;
  EXPECT_GT(std::abs(plan_y_there - 10.0), 0.5);
  EXPECT_NEAR(r.cost, t.duration(), 1e-9);
  // Without a detour, or with no room to rejoin, there is no repair.
  req.options.detour_rejoin_distance = 0.0;
  ASSERT_TRUE(search_->repair(req, {}, r).ok());
  EXPECT_FALSE(r.found);
}

TEST_P(Repair, TriesTheDetourWhenTheLatticesRepairIsTooSlowAndKeepsTheCheaper) {
  CostMap map = test::emptyMap(200, 100, 0.2);
  test::fillBox(map, 19.7, 9.7, 20.3, 10.3, cost::kLethal);
  auto shared = std::make_shared<const CostMap>(map);
  const Trajectory reference = straight(3.0, 37.0, 10.0);
  const plugin::PlanResult plan = planFrom3To(shared, 37.0);
  ASSERT_TRUE(plan.found);
  plugin::RepairRequest req = request(shared, reference, 1.0);
  plugin::PlanResult lattice_only;
  ASSERT_TRUE(search_->repair(req, {}, lattice_only).ok());
  ASSERT_TRUE(lattice_only.found);
  req.detour = plan.trajectory;
  plugin::PlanResult r;
  ASSERT_TRUE(search_->repair(req, {}, r).ok());  // the lattice's repair is good enough
  ASSERT_TRUE(r.found);
  EXPECT_FALSE(r.via_detour);
  EXPECT_DOUBLE_EQ(r.cost, lattice_only.cost);
  req.detour_when_slower_than = 0.0;  // never good enough: both are tried
  ASSERT_TRUE(search_->repair(req, {}, r).ok());
  ASSERT_TRUE(r.found);
  EXPECT_LE(r.cost, lattice_only.cost);
}

TEST_P(Repair, RejectsMalformedRequests) {
  auto shared = std::make_shared<const CostMap>(test::emptyMap(50, 50, 0.2));
  plugin::PlanResult r;
  EXPECT_EQ(search_->repair(request(nullptr, straight(1, 5, 5), 0.0), {}, r).code,
            plugin::StatusCode::kInvalidArgument);
  EXPECT_EQ(search_->repair(request(shared, Trajectory{}, 0.0), {}, r).code,
            plugin::StatusCode::kInvalidArgument);
  RepairOptions bad;
  bad.lateral_step = 0.0;
  const auto st = search_->repair(request(shared, straight(1, 5, 5), 0.0, bad), {}, r);
  EXPECT_EQ(st.code, plugin::StatusCode::kInvalidArgument);
  EXPECT_NE(st.message.find("lateral_step"), std::string::npos);
  EXPECT_EQ(search_->repair(request(shared, straight(1, 30, 5), 0.0), {}, r).code,
            plugin::StatusCode::kInvalidArgument);
  plugin::RepairRequest off = request(shared, straight(1, 5, 5), 0.0);
  off.detour = straight(1, 30, 5);
  const auto detour_st = search_->repair(off, {}, r);
  EXPECT_EQ(detour_st.code, plugin::StatusCode::kInvalidArgument);
  EXPECT_NE(detour_st.message.find("detour"), std::string::npos);
  RepairOptions negative;
  negative.detour_rejoin_distance = -1.0;
  const auto neg_st = search_->repair(request(shared, straight(1, 5, 5), 0.0, negative), {}, r);
  EXPECT_EQ(neg_st.code, plugin::StatusCode::kInvalidArgument);
  EXPECT_NE(neg_st.message.find("detour_rejoin_distance"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Plugins, Repair, ::testing::Values("state_lattice", "keasl"));

/// Three cycles through the real KEASL and tseasl_alpha: a new tree beyond a wall's near gap
/// (repaired), then the near gap closes (no lateral shift gets through; t_now takes the far gap).
/// Returns the third cycle's result and the second's published trajectory.
std::pair<plugin::CycleResult, Trajectory> passageCloses(bool rejoin_new) {
  host::PluginLoader loader({test::pluginDir()});
  auto space = loader.createSearchSpace("keasl");
  EXPECT_TRUE(space->configure(RobotModel::warthog(), {}).ok());
  auto search = host::makeContext(space);
  auto arbiter = loader.createArbiter("tseasl_alpha");
  EXPECT_TRUE(arbiter->configure({{"alpha", 0.95}, {"repair_rejoin_new", rejoin_new}}).ok());
  auto cycle = host::makeContext(arbiter);
  // A wall with a near gap on the straight line and a far gap 14 m aside.
  CostMap world = test::emptyMap(200, 150, 0.2);  // 40 m x 30 m
  test::fillBox(world, 19.0, 0.0, 21.0, 30.0, cost::kLethal);
  test::fillBox(world, 19.0, 7.5, 21.0, 12.5, cost::kFree);
  test::fillBox(world, 19.0, 22.0, 21.0, 28.0, cost::kFree);
  const RobotState start{{3.0, 10.0, 0.0}, 0.0};
  const Pose2 goal{37.0, 10.0, 0.0};
  auto run = [&](const CostMap& m, const RobotState& s, std::uint64_t n) {
    plugin::CycleResult r;
    const auto st =
        cycle->runCycle({std::make_shared<const CostMap>(m), s, goal, 1, n, false, {}}, *search, {}, r);
    EXPECT_TRUE(st.ok()) << st.toString();
    return r;
  };
  auto r = run(world, start, 1);
  EXPECT_EQ(r.decision.route, Route::kFirstCycle);
  // A new tree on the trajectory beyond the wall: t_prev' collides and is repaired around it.
  CostMap treed = world;
  test::fillBox(treed, 29.6, 9.6, 30.4, 10.4, cost::kLethal);
  const auto p = r.selected.interpolateAtArcLength(2.0);
  r = run(treed, {p.pose(), p.v}, 2);
  EXPECT_TRUE(r.decision.prev_collided);
  EXPECT_GT(r.decision.cost_prev_repaired, 0.0);
  EXPECT_EQ(r.decision.route, Route::kPreviousRepaired) << plugin::toString(r.decision.route);
  Trajectory repaired = r.selected;
  // The near gap closes.
  CostMap closed = treed;
  test::fillBox(closed, 19.0, 7.5, 21.0, 12.5, cost::kLethal);
  const auto q = r.selected.interpolateAtArcLength(2.0);
  r = run(closed, {q.pose(), q.v}, 3);
  EXPECT_TRUE(r.decision.prev_collided);
  return {r, repaired};
}

bool throughTheFarGap(const Trajectory& t) {
  return std::any_of(t.points.begin(), t.points.end(), [](const auto& pt) { return pt.y > 21.0; });
}

TEST(BlueRoute, RepairedWhileItCanBeThenJoinedBackFromTheNewPlansWayRound) {
  const auto [r, previous] = passageCloses(true);
  EXPECT_EQ(r.decision.route, Route::kPreviousRejoined) << plugin::toString(r.decision.route);
  EXPECT_TRUE(throughTheFarGap(r.selected));
  // Its end is the previous trajectory, point for point (here it rejoins just before the goal);
  // t_now's is not.
  const auto& end = r.selected.points.back();
  EXPECT_LT(distanceToPolyline(previous, end.position()), 1e-9);
  const auto selected_near_end = r.selected.interpolateAtArcLength(r.selected.length() - 1.0);
  EXPECT_LT(distanceToPolyline(previous, selected_near_end.position()), 1e-9);
  const auto now_near_end = r.t_now.interpolateAtArcLength(r.t_now.length() - 1.0);
  EXPECT_GT(distanceToPolyline(previous, now_near_end.position()), 0.5);
  EXPECT_GE(r.decision.cost_now, 0.95 * r.decision.cost_prev_repaired);
}

TEST(BlueRoute, ThePapersRulePublishesTheNewPlanWhenTheRepairFails) {
  const auto [r, previous] = passageCloses(false);
  EXPECT_EQ(r.decision.route, Route::kNewAfterFailedRepair) << plugin::toString(r.decision.route);
  EXPECT_TRUE(throughTheFarGap(r.selected));
}

}  // namespace
}  // namespace tseasl
