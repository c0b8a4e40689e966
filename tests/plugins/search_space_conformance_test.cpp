// One conformance suite for every search-space plugin, loaded from its .so as a user would:
// parameters, plan / reset / plan, immediate cancel, tiny deadline, load / unload / reload, bad
// input, no path, and the physical validity of every trajectory.
#include "test_support.hpp"
#include "tseasl/core/evaluation.hpp"
#include "tseasl/core/forest.hpp"
#include "tseasl/host/plugin_loader.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <thread>

namespace tseasl {
namespace {

using plugin::PlanRequest;
using plugin::PlanResult;
using plugin::StatusCode;

std::shared_ptr<const CostMap> testForest(std::uint64_t seed) {
  ForestOptions o;
  o.width_m = 60.0;
  o.height_m = 60.0;
  o.resolution = 0.2;
  o.tree_cover = 0.07;
  o.seed = seed;
  o.keep_clear = {{5.0, 5.0, 3.0}, {52.0, 50.0, 3.0}};
  return std::make_shared<const CostMap>(generateForest(o));
}

class SearchSpaceConformance : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    loader_ = std::make_unique<host::PluginLoader>(std::vector<std::filesystem::path>{test::pluginDir()});
  }
  std::shared_ptr<plugin::SearchSpace> configured(const plugin::ParameterMap& params = {}) {
    auto space = loader_->createSearchSpace(GetParam());
    const auto st = space->configure(robot_, params);
    EXPECT_TRUE(st.ok()) << st.toString();
    return space;
  }
  /// Checks a trajectory point by point against the robot's limits and the map.
  void expectValid(const PlanResult& r, const PlanRequest& req, double goal_tolerance) {
    ASSERT_TRUE(r.found);
    const Trajectory& t = r.trajectory;
    ASSERT_GE(t.size(), 2U);
    const auto r_map = req.map->resolution();
    EXPECT_LE(std::hypot(t.front().x - req.start.pose.x, t.front().y - req.start.pose.y), r_map * 0.75);
    EXPECT_LE(angleDistance(t.front().yaw, req.start.pose.yaw), std::numbers::pi / 16 + 1e-9);
    EXPECT_LE(std::hypot(t.back().x - req.goal.x, t.back().y - req.goal.y), goal_tolerance + 1e-9);
    EXPECT_NEAR(r.cost, t.duration(), 1e-9);
    EXPECT_DOUBLE_EQ(t.back().v, 0.0);
    const CollisionChecker checker(req.map, robot_, UnknownCellPolicy{});
    const double tol = 1e-6;
    for (std::size_t k = 0; k < t.size(); ++k) {
      const auto& p = t.points[k];
      EXPECT_FALSE(checker.inCollision(p.pose())) << "sample " << k;
      EXPECT_LE(p.v, robot_.max_speed + tol);
      EXPECT_LE(std::abs(p.kappa), 1.0 / robot_.min_turning_radius + tol);
      EXPECT_LE(p.v * p.v * std::abs(p.kappa), robot_.max_lateral_accel + tol);
      if (k == 0) continue;
      const auto& q = t.points[k - 1];
      const double ds = p.s - q.s;
      EXPECT_GT(ds, 0.0);
      EXPECT_LE(p.v * p.v - q.v * q.v, 2 * robot_.max_accel * ds + tol);
      EXPECT_GE(p.v * p.v - q.v * q.v, -2 * robot_.max_decel * ds - tol);
      EXPECT_LE(std::hypot(p.x - q.x, p.y - q.y), ds + 1e-6);  // s is the arc length (to integration error)
    }
  }
  RobotModel robot_ = RobotModel::warthog();
  std::unique_ptr<host::PluginLoader> loader_;
};

TEST_P(SearchSpaceConformance, DescribesValidParameters) {
  auto space = loader_->createSearchSpace(GetParam());
  const auto params = space->describeParameters();
  ASSERT_FALSE(params.empty());
  plugin::ParameterMap defaults;
  for (const auto& p : params) {
    EXPECT_FALSE(p.name.empty());
    EXPECT_FALSE(p.description.empty()) << p.name;
    defaults[p.name] = p.default_value;
  }
  EXPECT_TRUE(plugin::validateParameters(params, defaults).ok());
}

TEST_P(SearchSpaceConformance, RejectsBadConfigurationNamingTheKey) {
  auto expectRejected = [&](const plugin::ParameterMap& params, const std::string& needle) {
    auto space = loader_->createSearchSpace(GetParam());
    const auto st = space->configure(robot_, params);
    EXPECT_EQ(st.code, StatusCode::kInvalidArgument);
    EXPECT_NE(st.message.find(needle), std::string::npos) << st.message;
  };
  expectRejected({{"lattice_spcing", 1.0}}, "unknown parameter 'lattice_spcing'");
  expectRejected({{"lattice_spacing", -1.0}}, "lattice_spacing");
  expectRejected({{"unknown_policy", std::string("maybe")}}, "unknown_policy");
  expectRejected({{"eps_initial", std::string("three")}}, "eps_initial");
  expectRejected({{"lattice_spacing", 0.3}}, "precompute_resolution");
  auto space = configured();
  EXPECT_EQ(space->configure(robot_, {}).code, StatusCode::kFailedPrecondition);
  auto fresh = loader_->createSearchSpace(GetParam());
  std::unique_ptr<plugin::SearchContext> ctx;
  EXPECT_EQ(fresh->createContext(ctx).code, StatusCode::kFailedPrecondition);
}

TEST_P(SearchSpaceConformance, PlansValidTrajectoriesInAForest) {
  auto ctx = host::makeContext(configured());
  for (std::uint64_t seed : {1U, 2U, 3U}) {
    PlanRequest req{testForest(seed), {{5.0, 5.0, 0.3}, 0.0}, {52.0, 50.0, 0.0}, true, {}};
    PlanResult r;
    ASSERT_TRUE(ctx->plan(req, {}, r).ok());
    expectValid(r, req, 1.0);
    EXPECT_FALSE(r.open_nodes.empty());
    EXPECT_FALSE(r.closed_nodes.empty());
    EXPECT_GE(r.planning_ms, r.first_solution_ms);
    ASSERT_FALSE(r.solutions.empty());
    EXPECT_EQ(r.final_eps, 1.0);
  }
}

TEST_P(SearchSpaceConformance, StartsFromTheRobotsSpeed) {
  auto ctx = host::makeContext(configured());
  PlanRequest req{testForest(4), {{5.0, 5.0, 0.0}, 1.5}, {52.0, 50.0, 0.0}, false, {}};
  PlanResult r;
  ASSERT_TRUE(ctx->plan(req, {}, r).ok());
  expectValid(r, req, 1.0);
  EXPECT_NEAR(r.trajectory.front().v, 1.5, 1e-9);
}

TEST_P(SearchSpaceConformance, PlanResetPlanGivesTheSameResult) {
  auto ctx = host::makeContext(configured());
  PlanRequest req{testForest(5), {{5.0, 5.0, 0.0}, 0.0}, {52.0, 50.0, 0.0}, false, {}};
  PlanResult a;
  PlanResult b;
  PlanResult c;
  ASSERT_TRUE(ctx->plan(req, {}, a).ok());
  ASSERT_TRUE(ctx->plan(req, {}, b).ok());
  ctx->reset();
  ASSERT_TRUE(ctx->plan(req, {}, c).ok());
  EXPECT_DOUBLE_EQ(a.cost, b.cost);
  EXPECT_DOUBLE_EQ(a.cost, c.cost);
  EXPECT_EQ(a.expansions, c.expansions);
}

TEST_P(SearchSpaceConformance, ImmediateCancelAndTinyDeadlineReturnPromptly) {
  auto ctx = host::makeContext(configured());
  PlanRequest req{testForest(6), {{5.0, 5.0, 0.0}, 0.0}, {52.0, 50.0, 0.0}, false, {}};
  std::atomic<bool> cancel{true};
  StopCondition stop;
  stop.cancel = &cancel;
  PlanResult r;
  ASSERT_TRUE(ctx->plan(req, stop, r).ok());
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.stop, StopReason::kCancelled);
  PlanResult t;
  ASSERT_TRUE(ctx->plan(req, StopCondition::after(std::chrono::microseconds(1)), t).ok());
  EXPECT_NE(t.stop, StopReason::kNone);
  EXPECT_FALSE(t.no_path);
  // And the context still plans normally afterwards.
  PlanResult ok;
  ASSERT_TRUE(ctx->plan(req, {}, ok).ok());
  EXPECT_TRUE(ok.found);
}

TEST_P(SearchSpaceConformance, ADeadlineStopsAPlanWhoseHeuristicMustCrossAHugeMap) {
  // 2000 x 2000 cells, the goal 380 m away: the heuristic's first search alone takes longer than
  // the deadline; it answers lower bounds once the deadline has passed, so the plan stops near it.
  ForestOptions o;
  o.width_m = 400.0;
  o.height_m = 400.0;
  o.tree_cover = 0.05;
  o.seed = 3;
  o.keep_clear = {{10.0, 200.0, 3.0}, {390.0, 200.0, 3.0}};
  auto map = std::make_shared<const CostMap>(generateForest(o));
  auto ctx = host::makeContext(configured({{"time_budget_ms", 600000.0}}));
  PlanRequest req{map, {{10.0, 200.0, 0.0}, 0.0}, {390.0, 200.0, 0.0}, false, {}};
  PlanResult r;
  ASSERT_TRUE(ctx->plan(req, StopCondition::after(std::chrono::milliseconds(50)), r).ok());
  EXPECT_EQ(r.stop, StopReason::kDeadline);
  EXPECT_FALSE(r.no_path);
  // Generous (sanitizer builds, a shared machine): without the interruption the heuristic's
  // search runs for about a second here.
  EXPECT_LT(r.planning_ms, 400.0);
  // The same context then finds a path for the same query, from the heuristic search it kept.
  PlanResult next;
  StopCondition first_solution;
  first_solution.max_expansions = 2000;
  ASSERT_TRUE(ctx->plan(req, first_solution, next).ok());
  EXPECT_EQ(next.heuristic_search, "kept");
  EXPECT_TRUE(next.found);
}

TEST_P(SearchSpaceConformance, LoadUnloadReload) {
  auto map = testForest(7);
  PlanRequest req{map, {{5.0, 5.0, 0.0}, 0.0}, {52.0, 50.0, 0.0}, false, {}};
  double first = 0.0;
  for (int round = 0; round < 3; ++round) {
    loader_ = std::make_unique<host::PluginLoader>(std::vector<std::filesystem::path>{test::pluginDir()});
    auto ctx = host::makeContext(configured());
    PlanResult r;
    ASSERT_TRUE(ctx->plan(req, {}, r).ok());
    ASSERT_TRUE(r.found);
    if (round == 0) first = r.cost;
    EXPECT_DOUBLE_EQ(r.cost, first);
    ctx.reset();
    loader_.reset();
  }
}

TEST_P(SearchSpaceConformance, BadInputIsAnInvalidArgumentNamingTheProblem) {
  auto ctx = host::makeContext(configured());
  auto map = testForest(8);
  auto expectInvalid = [&](const PlanRequest& req, const std::string& needle) {
    PlanResult r;
    const auto st = ctx->plan(req, {}, r);
    EXPECT_EQ(st.code, StatusCode::kInvalidArgument) << st.toString();
    EXPECT_NE(st.message.find(needle), std::string::npos) << st.message;
  };
  expectInvalid({nullptr, {{5, 5, 0}, 0}, {50, 50, 0}, false, {}}, "no map");
  expectInvalid({map, {{-5, 5, 0}, 0}, {50, 50, 0}, false, {}}, "off the map");
  expectInvalid({map, {{5, 5, 0}, 0}, {50, 500, 0}, false, {}}, "off the map");
  expectInvalid({map, {{std::nan(""), 5, 0}, 0}, {50, 50, 0}, false, {}}, "not finite");
  expectInvalid({map, {{5, 5, 0}, 1e48}, {50, 50, 0}, false, {}}, "start speed");
  expectInvalid({map, {{5, 5, 0}, -101.0}, {50, 50, 0}, false, {}}, "start speed");
  CostMap walled = *map;
  for (int j = 0; j < walled.height(); ++j) {
    for (int i = 0; i < 20; ++i) walled.set(i, j, cost::kLethal);
  }
  expectInvalid({std::make_shared<const CostMap>(walled), {{2, 5, 0}, 0}, {50, 50, 0}, false, {}},
                "in collision");
  expectInvalid({std::make_shared<const CostMap>(walled), {{10, 5, 0}, 0}, {1, 1, 0}, false, {}},
                "in collision");
  PathEvaluation eval;
  EXPECT_EQ(ctx->evaluate({map, Trajectory{}, 0.0}, eval).code, StatusCode::kInvalidArgument);
  // A resolution whose tables would be too large to build (1 m spacing at 1 cm: 100 cells a
  // step), and one the spacing is not a whole number of cells of.
  const auto fine = std::make_shared<const CostMap>(test::emptyMap(400, 400, 0.01));
  expectInvalid({fine, {{0.5, 2, 0}, 0}, {3.5, 2, 0}, false, {}}, "too fine");
  const auto odd = std::make_shared<const CostMap>(test::emptyMap(100, 100, 0.3));
  expectInvalid({odd, {{2, 15, 0}, 0}, {25, 15, 0}, false, {}}, "not a whole number");
}

TEST_P(SearchSpaceConformance, ReportsNoPathWhenTheGoalIsWalledOff) {
  auto ctx = host::makeContext(configured());
  CostMap map = test::emptyMap(150, 150, 0.2);
  test::fillBox(map, 18.0, 0.0, 18.6, 30.0, cost::kLethal);
  PlanResult r;
  ASSERT_TRUE(
      ctx->plan({std::make_shared<const CostMap>(map), {{4, 15, 0}, 0}, {25, 15, 0}, false, {}}, {}, r).ok());
  EXPECT_FALSE(r.found);
  EXPECT_TRUE(r.no_path);
}

TEST_P(SearchSpaceConformance, ContextsOfOneManagerRunConcurrentlyWithoutInterference) {
  // No time budget: the anytime search runs to eps = 1 however slow the machine (a sanitizer build,
  // four threads on two cores), so alone and together must agree exactly.
  auto space = configured({{"time_budget_ms", 600000.0}});
  std::vector<std::shared_ptr<const CostMap>> maps{testForest(11), testForest(12), testForest(13),
                                                   testForest(14)};
  std::vector<double> alone;
  for (const auto& m : maps) {
    auto ctx = host::makeContext(space);
    PlanResult r;
    ASSERT_TRUE(ctx->plan({m, {{5, 5, 0}, 0}, {52, 50, 0}, false, {}}, {}, r).ok());
    alone.push_back(r.found ? r.cost : -1.0);
  }
  std::vector<double> together(maps.size(), -2.0);
  std::vector<std::thread> threads;
  for (std::size_t k = 0; k < maps.size(); ++k) {
    threads.emplace_back([&, k] {
      auto ctx = host::makeContext(space);
      for (int rep = 0; rep < 2; ++rep) {
        PlanResult r;
        if (ctx->plan({maps[k], {{5, 5, 0}, 0}, {52, 50, 0}, false, {}}, {}, r).ok())
          together[k] = r.found ? r.cost : -1.0;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(alone, together);
}

INSTANTIATE_TEST_SUITE_P(Plugins, SearchSpaceConformance, ::testing::Values("state_lattice", "keasl"));

}  // namespace
}  // namespace tseasl
