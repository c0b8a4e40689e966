// The repair of the previous trajectory (the t_prev' optimizer) in both lattice search spaces,
// loaded from their .so, and the blue route of the paper through the real tseasl_alpha arbiter.
#include "test_support.hpp"
#include "tseasl/core/evaluation.hpp"
#include "tseasl/host/plugin_loader.hpp"

#include <gtest/gtest.h>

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
  std::unique_ptr<host::PluginLoader> loader_;
  std::shared_ptr<plugin::SearchContext> search_;
};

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
  ASSERT_TRUE(search_->repair({shared, reference, 1.0, {}}, {}, r).ok());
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
  ASSERT_TRUE(search_->repair({shared, reference, 1.0, near}, {}, a).ok());
  ASSERT_TRUE(search_->repair({shared, reference, 1.0, whole}, {}, b).ok());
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
  ASSERT_TRUE(search_->repair({shared, straight(3.0, 37.0, 10.0), 0.0, {}}, {}, r).ok());
  EXPECT_FALSE(r.found);
  EXPECT_TRUE(r.no_path);
}

TEST_P(Repair, RejectsMalformedRequests) {
  auto shared = std::make_shared<const CostMap>(test::emptyMap(50, 50, 0.2));
  plugin::PlanResult r;
  EXPECT_EQ(search_->repair({nullptr, straight(1, 5, 5), 0.0, {}}, {}, r).code,
            plugin::StatusCode::kInvalidArgument);
  EXPECT_EQ(search_->repair({shared, Trajectory{}, 0.0, {}}, {}, r).code,
            plugin::StatusCode::kInvalidArgument);
  RepairOptions bad;
  bad.lateral_step = 0.0;
  const auto st = search_->repair({shared, straight(1, 5, 5), 0.0, bad}, {}, r);
  EXPECT_EQ(st.code, plugin::StatusCode::kInvalidArgument);
  EXPECT_NE(st.message.find("lateral_step"), std::string::npos);
  EXPECT_EQ(search_->repair({shared, straight(1, 30, 5), 0.0, {}}, {}, r).code,
            plugin::StatusCode::kInvalidArgument);
}

INSTANTIATE_TEST_SUITE_P(Plugins, Repair, ::testing::Values("state_lattice", "keasl"));

TEST(BlueRoute, RepairedWhileItCanBeThenTheNewPlanWhenThePassageCloses) {
  host::PluginLoader loader({test::pluginDir()});
  auto space = loader.createSearchSpace("keasl");
  ASSERT_TRUE(space->configure(RobotModel::warthog(), {}).ok());
  auto search = host::makeContext(space);
  auto arbiter = loader.createArbiter("tseasl_alpha");
  ASSERT_TRUE(arbiter->configure({{"alpha", 0.95}}).ok());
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
        cycle->runCycle({std::make_shared<const CostMap>(m), s, goal, 1, n, false}, *search, {}, r);
    EXPECT_TRUE(st.ok()) << st.toString();
    return r;
  };
  auto r = run(world, start, 1);
  ASSERT_EQ(r.decision.route, Route::kFirstCycle);
  // A new tree on the trajectory beyond the wall: t_prev' collides and is repaired around it.
  CostMap treed = world;
  test::fillBox(treed, 29.6, 9.6, 30.4, 10.4, cost::kLethal);
  const auto p = r.selected.interpolateAtArcLength(2.0);
  r = run(treed, {p.pose(), p.v}, 2);
  EXPECT_TRUE(r.decision.prev_collided);
  EXPECT_GT(r.decision.cost_prev_repaired, 0.0);
  EXPECT_EQ(r.decision.route, Route::kPreviousRepaired) << plugin::toString(r.decision.route);
  // The near gap closes: no lateral shift gets through, the repair fails, t_now takes the far gap.
  CostMap closed = treed;
  test::fillBox(closed, 19.0, 7.5, 21.0, 12.5, cost::kLethal);
  const auto q = r.selected.interpolateAtArcLength(2.0);
  r = run(closed, {q.pose(), q.v}, 3);
  EXPECT_TRUE(r.decision.prev_collided);
  EXPECT_EQ(r.decision.route, Route::kNewAfterFailedRepair) << plugin::toString(r.decision.route);
  bool far_gap = false;
  for (const auto& pt : r.selected.points) far_gap = far_gap || pt.y > 21.0;
  EXPECT_TRUE(far_gap);
}

}  // namespace
}  // namespace tseasl
