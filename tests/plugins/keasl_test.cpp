// KEASL's own properties, loaded from its .so: exact start, terrain awareness, and adaptation
// finding a route the plain lattice at the same spacing cannot take.
#include "test_support.hpp"
#include "tseasl/core/evaluation.hpp"
#include "tseasl/core/forest.hpp"
#include "tseasl/core/mhd.hpp"
#include "tseasl/host/plugin_loader.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace tseasl {
namespace {

using plugin::PlanRequest;
using plugin::PlanResult;

class Keasl : public ::testing::Test {
 protected:
  void SetUp() override {
    loader_ = std::make_unique<host::PluginLoader>(std::vector<std::filesystem::path>{test::pluginDir()});
  }
  std::shared_ptr<plugin::SearchContext> context(const std::string& type,
                                                 const plugin::ParameterMap& params = {},
                                                 const RobotModel& robot = RobotModel::warthog()) {
    auto space = loader_->createSearchSpace(type);
    const auto st = space->configure(robot, params);
    EXPECT_TRUE(st.ok()) << st.toString();
    return host::makeContext(space);
  }
  PlanResult plan(plugin::SearchContext& ctx, const CostMap& map, const RobotState& start,
                  const Pose2& goal) {
    PlanResult r;
    const auto st = ctx.plan({std::make_shared<const CostMap>(map), start, goal, false, {}}, {}, r);
    EXPECT_TRUE(st.ok()) << st.toString();
    return r;
  }
  std::unique_ptr<host::PluginLoader> loader_;
};

TEST_F(Keasl, TrajectoryStartsExactlyAtTheRobotsPose) {
  auto ctx = context("keasl");
  ForestOptions o;
  o.width_m = 50;
  o.height_m = 50;
  o.seed = 21;
  o.keep_clear = {{6, 6, 4}, {44, 42, 3}};
  const CostMap map = generateForest(o);
  for (const Pose2& start : {Pose2{6.13, 5.87, 0.31}, Pose2{5.55, 6.42, -0.2}, Pose2{6.0, 6.0, 1.0}}) {
    const PlanResult r = plan(*ctx, map, {start, 0.7}, {44, 42, 0});
    ASSERT_TRUE(r.found);
    EXPECT_NEAR(r.trajectory.front().x, start.x, 1e-9);
    EXPECT_NEAR(r.trajectory.front().y, start.y, 1e-9);
    EXPECT_NEAR(normalizeAngle(r.trajectory.front().yaw - start.yaw), 0.0, 1e-9);
    EXPECT_NEAR(r.trajectory.front().v, 0.7, 1e-9);
    for (const auto& p : r.trajectory.points) EXPECT_LE(std::abs(p.kappa), 0.5 + 1e-9);
  }
}

TEST_F(Keasl, ARobotInsideItsPaddingLeavesItAndKeepsThePaddingAfterwards) {
  RobotModel padded = RobotModel::warthog();
  padded.padFootprint(0.2);
  auto ctx = context("keasl", {}, padded);
  CostMap map = test::emptyMap(300, 200, 0.1);
  test::fillBox(map, 5.8, 10.76, 6.2, 11.4, cost::kLethal);  // 0.1 m beside the body's left side
  const RobotState start{{6.0, 10.0, 0.0}, 0.0};
  auto shared = std::make_shared<const CostMap>(map);
  const CollisionChecker checker(shared, padded, UnknownCellPolicy{});
  ASSERT_TRUE(checker.inCollision(start.pose));
  ASSERT_FALSE(checker.bodyInCollision(start.pose));
  const PlanResult r = plan(*ctx, map, start, {25.0, 10.0, 0.0});
  ASSERT_TRUE(r.found);
  EXPECT_TRUE(evaluatePath(r.trajectory, 0.0, checker).collision_free);
  bool left = false;
  for (const auto& p : r.trajectory.points) {
    EXPECT_FALSE(checker.bodyInCollision(p.pose()));
    left = left || !checker.inCollision(p.pose());
    if (left) {
      EXPECT_FALSE(checker.inCollision(p.pose())) << "back inside the margin at x = " << p.x;
    }
  }
  EXPECT_TRUE(left);
  // A body that touches is still refused.
  test::fillBox(map, 5.8, 10.6, 6.2, 11.4, cost::kLethal);
  PlanResult refused;
  const auto st =
      ctx->plan({std::make_shared<const CostMap>(map), start, {25.0, 10.0, 0.0}, false, {}}, {}, refused);
  EXPECT_EQ(st.code, plugin::StatusCode::kInvalidArgument);
}

TEST_F(Keasl, ARobotWithATreeInItsPaddingNeverDrivesItsBodyOverIt) {
  // A tree cell inside the padding, not touching the body, on the side the goal lies. A start edge
  // may end with the tree still in the padding; lattice edges are checked by swaths that leave out
  // the cells of their start's padded footprint, so from such a state they could turn the body
  // over the tree. Seen in the closed-loop experiment, after a turn in place beside a tree.
  RobotModel padded = RobotModel::warthog();
  padded.padFootprint(0.1);
  auto ctx = context("keasl", {{"lattice_spacing", 1.0}, {"lateral_offsets", std::vector<double>{-2, 0, 2}}},
                     padded);
  int in_margin = 0;
  int found = 0;
  // The cells of the experiment's case (world 9 of the 8 % cover forests), moved to this map.
  CostMap map = test::emptyMap(250, 200, 0.2);  // 50 m x 40 m
  for (const Vec2& c :
       std::vector<Vec2>{{8.5, 11.3}, {8.1, 11.5}, {8.3, 11.5}, {8.5, 11.5}, {8.7, 11.5}, {8.9, 11.5}}) {
    const CellIndex cell = map.worldToCell(c.x(), c.y());
    map.set(cell.i, cell.j, cost::kLethal);
  }
  auto shared = std::make_shared<const CostMap>(map);
  const CollisionChecker checker(shared, padded, UnknownCellPolicy{});
  const std::vector<Pose2> goals = {{40.0, 25.0, 0.4}, {30.0, 32.0, 0.8}, {18.0, 34.0, 1.2}};
  for (const double dx : {-0.1, 0.0, 0.1}) {
    for (const double dy : {0.0, 0.04}) {
      for (const double yaw : {-0.05, 0.0}) {
        const RobotState start{{7.576 + dx, 10.502 + dy, yaw}, 0.0};
        if (checker.bodyInCollision(start.pose) || !checker.inCollision(start.pose)) continue;
        for (const Pose2& goal : goals) {
          ++in_margin;
          PlanResult r;
          const auto st = ctx->plan({shared, start, goal, false, {}}, {}, r);
          ASSERT_TRUE(st.ok()) << st.toString();
          if (!r.found) continue;
          ++found;
          for (const auto& p : r.trajectory.points) {
            ASSERT_FALSE(checker.bodyInCollision(p.pose()))
                << "start (" << start.pose.x << ", " << start.pose.y << ", " << yaw
                << "): the body touches the tree at x = " << p.x << ", y = " << p.y;
          }
          EXPECT_TRUE(evaluatePath(r.trajectory, 0.0, checker).collision_free);
        }
      }
    }
  }
  EXPECT_GE(in_margin, 15);  // the sweep does start inside the padding
  EXPECT_GT(found, in_margin / 2);
}

TEST_F(Keasl, SlowTerrainAcrossTheRouteMakesItSlowerAndNeverFaster) {
  auto ctx = context("keasl");
  CostMap free_map = test::emptyMap(200, 100, 0.2);  // 40 m x 20 m
  double previous = 0.0;
  for (const int band : {0, 40, 80, 120, 160, 200, 252}) {
    CostMap map = free_map;
    test::fillBox(map, 18.0, 0.0, 24.0, 20.0, static_cast<std::uint8_t>(band));  // across the whole map
    const PlanResult r = plan(*ctx, map, {{3, 10, 0}, 0.0}, {37, 10, 0});
    ASSERT_TRUE(r.found) << band;
    EXPECT_GE(r.cost, previous - 1e-9) << "band cost " << band;
    previous = r.cost;
    const double band_speed =
        RobotModel::warthog().terrainSpeed(static_cast<std::uint8_t>(band), UnknownCellPolicy{});
    for (const auto& p : r.trajectory.points) {
      if (p.x > 18.3 && p.x < 23.7) {
        EXPECT_LE(p.v, band_speed + 1e-9);
      }
    }
  }
}

TEST_F(Keasl, GoesAroundAPatchOfSlowTerrainWhenThatIsFaster) {
  auto ctx = context("keasl");
  CostMap map = test::emptyMap(200, 150, 0.2);  // 40 m x 30 m
  const PlanResult open = plan(*ctx, map, {{3, 15, 0}, 0.0}, {37, 15, 0});
  test::fillBox(map, 14.0, 11.0, 26.0, 19.0, 230);  // a brush patch on the straight line
  const PlanResult patched = plan(*ctx, map, {{3, 15, 0}, 0.0}, {37, 15, 0});
  ASSERT_TRUE(open.found && patched.found);
  EXPECT_GT(patched.cost, open.cost);
  bool detoured = false;
  for (const auto& p : patched.trajectory.points) detoured = detoured || std::abs(p.y - 15.0) > 4.0;
  EXPECT_TRUE(detoured);
  // Through the patch at its crawl speed would take far longer than the detour.
  EXPECT_LT(patched.cost,
            open.cost + 12.0 / RobotModel::warthog().terrainSpeed(230, UnknownCellPolicy{}) / 2.0);
}

TEST_F(Keasl, AdaptationFindsAPassageBetweenLatticeRows) {
  // A 4 m thick wall with one narrow corridor centred 0.4 m off the lattice rows (the lattice is
  // anchored on the start cell) and a far wide gap. No lattice row fits the corridor, so the plain
  // lattice must take the far gap; KEASL's nodes adapt sideways into the corridor.
  CostMap map = test::emptyMap(200, 150, 0.2);  // 40 m x 30 m
  const double row = 10.1;                      // start cell centre y: lattice rows at 10.1 + n
  test::fillBox(map, 18.0, 0.0, 22.0, 30.0, cost::kLethal);
  test::fillBox(map, 18.0, row + 0.4 - 0.8, 22.0, row + 0.4 + 0.8, cost::kFree);  // the 1.6 m corridor
  test::fillBox(map, 18.0, 25.0, 22.0, 30.0, cost::kFree);                        // the far gap
  const RobotState start{{5.1, row, 0.0}, 0.0};
  const Pose2 goal{35.1, row, 0.0};
  auto lattice = context("state_lattice");
  auto keasl = context("keasl");
  const PlanResult l = plan(*lattice, map, start, goal);
  const PlanResult k = plan(*keasl, map, start, goal);
  ASSERT_TRUE(l.found);
  ASSERT_TRUE(k.found);
  EXPECT_LT(k.cost, l.cost * 0.8);
  double max_dev = 0.0;
  for (const auto& p : k.trajectory.points) {
    max_dev = std::max(max_dev, std::abs(p.y - row));
    // In the corridor, within its +-0.21 m of play around row + 0.4: where no lattice row fits.
    if (p.x > 18.5 && p.x < 21.5) {
      EXPECT_NEAR(p.y, row + 0.4, 0.25);
    }
  }
  EXPECT_LT(max_dev, 2.0);  // KEASL stays near the straight line
  bool through_far_gap = false;
  for (const auto& p : l.trajectory.points) through_far_gap = through_far_gap || p.y > 24.0;
  EXPECT_TRUE(through_far_gap);
}

TEST_F(Keasl, TheWorldAnchoredLatticeIsTheSameFromNearbyStarts) {
  // Two robots a few cells apart, as one robot is from one cycle to the next: with the lattice
  // fixed in the world their trajectories join it and then coincide; anchored on the robot's cell
  // the lattice moves with the start and so does every later pose.
  const CostMap map = test::emptyMap(300, 100, 0.2);
  const Pose2 goal{55.0, 10.0, 0.0};
  const RobotState a{{5.0, 10.0, 0.0}, 0.0};
  const RobotState b{{5.3, 10.2, 0.0}, 0.0};
  auto tailGap = [&](const plugin::ParameterMap& params) {
    auto ctx = context("keasl", params);
    const PlanResult ra = plan(*ctx, map, a, goal);
    const PlanResult rb = plan(*ctx, map, b, goal);
    EXPECT_TRUE(ra.found && rb.found);
    EXPECT_NEAR(rb.trajectory.front().x, b.pose.x, 1e-9);
    EXPECT_NEAR(rb.trajectory.front().y, b.pose.y, 1e-9);
    return directedMhd(rb.trajectory.trimmedFrom(8.0), ra.trajectory);
  };
  EXPECT_LT(tailGap({}), 1e-6);  // the default
  EXPECT_GT(tailGap({{"lattice_anchor", std::string("robot")}}), 0.1);
}

TEST_F(Keasl, NeverSlowerThanThePlainLatticeOnForests) {
  // KEASL has an edge for every clear transition of the plain lattice and more, so its
  // trajectories are at least as fast (within the small differences of their cost models and
  // starts) and usually faster.
  auto lattice = context("state_lattice");
  auto keasl = context("keasl");
  int faster = 0;
  int compared = 0;
  for (std::uint64_t seed = 31; seed < 37; ++seed) {
    ForestOptions o;
    o.width_m = 60;
    o.height_m = 60;
    o.seed = seed;
    o.tree_cover = 0.08;
    o.keep_clear = {{5, 5, 3}, {54, 52, 3}};
    const CostMap map = generateForest(o);
    const PlanResult l = plan(*lattice, map, {{5, 5, 0.6}, 0.0}, {54, 52, 0});
    const PlanResult k = plan(*keasl, map, {{5, 5, 0.6}, 0.0}, {54, 52, 0});
    if (!l.found) continue;  // a forest without a passage: nothing to compare
    ++compared;
    ASSERT_TRUE(k.found) << "seed " << seed << ": the lattice found a path, KEASL did not";
    EXPECT_LE(k.cost, l.cost * 1.005) << "seed " << seed;
    faster += k.cost < l.cost ? 1 : 0;
  }
  EXPECT_GE(compared, 4);
  EXPECT_GE(faster, compared - 1);
}

TEST_F(Keasl, RejectsBadAdaptationSets) {
  auto expectRejected = [&](const plugin::ParameterMap& params, const std::string& needle) {
    auto space = loader_->createSearchSpace("keasl");
    const auto st = space->configure(RobotModel::warthog(), params);
    EXPECT_EQ(st.code, plugin::StatusCode::kInvalidArgument);
    EXPECT_NE(st.message.find(needle), std::string::npos) << st.message;
  };
  expectRejected({{"lateral_offsets", std::vector<double>{-1.5, 0, 1}}}, "whole numbers");
  expectRejected({{"lateral_offsets", std::vector<double>{-1, 1}}}, "must include 0");
  expectRejected({{"longitudinal_offsets", std::vector<double>{0, 0}}}, "repeated");
}

}  // namespace
}  // namespace tseasl
