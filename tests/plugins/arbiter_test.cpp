// The arbiters: the decision rule with the paper's numbers (a scripted search context returns the
// costs the paper reports), and one conformance suite for every arbiter plugin loaded from its .so
// with the real KEASL search space on real maps.
#include "test_support.hpp"
#include "tseasl/core/forest.hpp"
#include "tseasl/core/mhd.hpp"
#include "tseasl/host/plugin_loader.hpp"
#include "tseasl/plugin/arbitration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace tseasl {
namespace {

using plugin::CycleInput;
using plugin::CycleResult;
using plugin::Route;

/// A straight trajectory along y = 5 from x0 to x1.
Trajectory line(double x0, double x1, double y = 5.0) {
  std::vector<Pose2> poses;
  for (double x = x0; x <= x1 + 1e-9; x += 0.5) poses.push_back({x, y, 0.0});
  return Trajectory::fromPoses(poses);
}

/// Returns prescribed plans and evaluations, so the decision rule can be checked against the
/// paper's own costs.
class ScriptedSearch final : public plugin::SearchContext {
 public:
  double plan_cost = 0.0;
  Trajectory plan_path = line(0, 40, 5.0);
  double prev_cost = 0.0;
  bool prev_collides = false;

  plugin::Status plan(const plugin::PlanRequest&, const StopCondition&, plugin::PlanResult& r) override {
    r = {};
    r.found = true;
    r.trajectory = plan_path;
    r.cost = plan_cost;
    return {};
  }
  plugin::Status evaluate(const plugin::EvaluateRequest& req, PathEvaluation& out) override {
    out = {};
    out.trajectory = req.path;
    out.duration = out.cost = prev_cost;
    out.collision_free = !prev_collides;
    return {};
  }
  plugin::Status repair(const plugin::RepairRequest& req, const StopCondition&,
                        plugin::PlanResult& r) override {
    r = {};
    last_detour = req.detour;
    last_detour_threshold = req.detour_when_slower_than;
    if (repair_fails) return plugin::internalError("repair: the lateral lattice broke");
    if (!repairable) return {};
    r.found = true;
    r.trajectory = req.reference;
    for (auto& p : r.trajectory.points) p.y += 0.5;  // a small lateral shift
    r.cost = repaired_cost;
    r.via_detour = joins_detour;
    return {};
  }
  bool repairable = false;
  bool repair_fails = false;
  bool joins_detour = false;
  double repaired_cost = 0.0;
  Trajectory last_detour;
  double last_detour_threshold = 0.0;
  void reset() override {}
};

CycleInput inputAt(const std::shared_ptr<const CostMap>& map, double x, std::uint64_t goal_id = 1) {
  return {map, {{x, 5.0, 0.0}, 1.0}, {40.0, 5.0, 0.0}, goal_id, 0, false, {}};
}

TEST(ArbitrationRule, ThePapersThreeRoutes) {
  auto map = std::make_shared<const CostMap>(test::emptyMap(250, 50, 0.2));
  plugin::ArbitrationOptions o;
  o.alpha = 0.95;
  plugin::ArbitrationCycle cycle;
  ScriptedSearch search;
  CycleResult r;
  // First cycle: t_now is published.
  search.plan_cost = 60.0;
  ASSERT_TRUE(cycle.run(inputAt(map, 0.0), search, {}, o, r).ok());
  EXPECT_EQ(r.decision.route, Route::kFirstCycle);
  EXPECT_FALSE(r.decision.mhd_defined);
  // Orange: t_now 52.87 s is 6.98 % cheaper than t_prev' 56.83 s: switch.
  search.plan_cost = 52.87;
  search.prev_cost = 56.83;
  search.plan_path = line(0, 40, 6.0);
  ASSERT_TRUE(cycle.run(inputAt(map, 1.0), search, {}, o, r).ok());
  EXPECT_EQ(r.decision.route, Route::kNewCheaper);
  EXPECT_NEAR(r.decision.mhd, 1.0, 1e-9);
  // Red: 48.24, 48.28, 48.24 s against a t_prev' of 48.70 s: t_prev' kept three cycles running,
  // each a piece of the previous one (MHD exactly 0).
  for (const double now : {48.24, 48.28, 48.24}) {
    search.plan_cost = now;
    search.prev_cost = 48.70;
    search.plan_path = line(0, 40, 4.0);
    ASSERT_TRUE(cycle.run(inputAt(map, 2.0), search, {}, o, r).ok());
    EXPECT_EQ(r.decision.route, Route::kPreviousKept) << now;
    EXPECT_EQ(r.decision.mhd, 0.0);
    EXPECT_NEAR(r.selected.front().y, 6.0, 1e-9);
    EXPECT_DOUBLE_EQ(r.decision.cost_prev_updated, 48.70);
  }
  // Blue: t_prev' (42.01 s) in collision; its repair t_prev'' is kept against t_now 40.82 s, which
  // is not 5 % cheaper; when the repair fails, t_now is published.
  search.prev_collides = true;
  search.prev_cost = 42.01;
  search.repairable = true;
  search.repaired_cost = 42.0;
  search.plan_cost = 40.8236;
  ASSERT_TRUE(cycle.run(inputAt(map, 3.0), search, {}, o, r).ok());
  EXPECT_TRUE(r.decision.prev_evaluated);
  EXPECT_TRUE(r.decision.prev_collided);
  EXPECT_EQ(r.decision.route, Route::kPreviousRepaired);
  EXPECT_DOUBLE_EQ(r.decision.cost_prev_repaired, 42.0);
  EXPECT_NEAR(r.selected.front().y, 6.5, 1e-9);
  search.repairable = false;
  ASSERT_TRUE(cycle.run(inputAt(map, 4.0), search, {}, o, r).ok());
  EXPECT_EQ(r.decision.route, Route::kNewAfterFailedRepair);
  EXPECT_NEAR(r.selected.front().y, 4.0, 1e-9);
}

TEST(ArbitrationRule, ARepairThatFailsWithAnErrorIsReportedNotHidden) {
  auto map = std::make_shared<const CostMap>(test::emptyMap(250, 50, 0.2));
  plugin::ArbitrationOptions o;
  plugin::ArbitrationCycle cycle;
  ScriptedSearch search;
  CycleResult r;
  search.plan_cost = 60.0;
  ASSERT_TRUE(cycle.run(inputAt(map, 0.0), search, {}, o, r).ok());
  EXPECT_FALSE(r.decision.prev_evaluated) << "no t_prev on a first cycle: nothing evaluated";
  EXPECT_FALSE(r.decision.prev_collided);
  search.prev_collides = true;
  search.repair_fails = true;
  ASSERT_TRUE(cycle.run(inputAt(map, 1.0), search, {}, o, r).ok());
  EXPECT_EQ(r.decision.route, Route::kNewAfterFailedRepair);
  EXPECT_EQ(r.decision.repair_error_code, "INTERNAL");
  EXPECT_EQ(r.decision.repair_error, "repair: the lateral lattice broke");
  EXPECT_TRUE(r.decision.repair_note.empty());
  // A repair that simply finds no way round is not an error.
  search.repair_fails = false;
  ASSERT_TRUE(cycle.run(inputAt(map, 2.0), search, {}, o, r).ok());
  EXPECT_EQ(r.decision.route, Route::kNewAfterFailedRepair);
  EXPECT_TRUE(r.decision.repair_error_code.empty());
}

TEST(ArbitrationRule, TheBaselinePublishesTNowUncomparedAndEvaluatesNothing) {
  auto map = std::make_shared<const CostMap>(test::emptyMap(250, 50, 0.2));
  plugin::ArbitrationOptions pass;
  pass.always_publish_new = true;
  plugin::ArbitrationCycle cycle;
  ScriptedSearch search;
  CycleResult r;
  search.plan_cost = 50.0;
  ASSERT_TRUE(cycle.run(inputAt(map, 0.0), search, {}, pass, r).ok());
  EXPECT_EQ(r.decision.route, Route::kFirstCycle);
  search.prev_collides = true;
  ASSERT_TRUE(cycle.run(inputAt(map, 1.0), search, {}, pass, r).ok());
  EXPECT_EQ(r.decision.route, Route::kNewUncompared);
  EXPECT_STREQ(plugin::toString(r.decision.route), "new_uncompared");
  EXPECT_FALSE(r.decision.prev_evaluated);
  EXPECT_FALSE(r.decision.prev_collided) << "not evaluated, so not said to collide";
}

TEST(ArbitrationRule, OffersTNowAsTheDetourToJoinBackAndNamesThatRoute) {
  auto map = std::make_shared<const CostMap>(test::emptyMap(250, 50, 0.2));
  for (const bool rejoin : {true, false}) {
    plugin::ArbitrationOptions o;
    o.alpha = 0.95;
    o.repair_rejoin_new = rejoin;
    plugin::ArbitrationCycle cycle;
    ScriptedSearch search;
    CycleResult r;
    search.plan_cost = 60.0;
    ASSERT_TRUE(cycle.run(inputAt(map, 0.0), search, {}, o, r).ok());
    search.prev_collides = true;
    search.repairable = true;
    search.joins_detour = rejoin;
    search.repaired_cost = 57.0;
    search.plan_cost = 57.0;
    search.plan_path = line(0, 40, 7.0);
    ASSERT_TRUE(cycle.run(inputAt(map, 1.0), search, {}, o, r).ok());
    EXPECT_EQ(r.decision.route, rejoin ? Route::kPreviousRejoined : Route::kPreviousRepaired);
    EXPECT_STREQ(plugin::toString(r.decision.route), rejoin ? "previous_rejoined" : "previous_repaired");
    if (rejoin) {
      ASSERT_EQ(search.last_detour.size(), search.plan_path.size());
      EXPECT_NEAR(search.last_detour.front().y, 7.0, 1e-12);        // t_now
      EXPECT_DOUBLE_EQ(search.last_detour_threshold, 57.0 / 0.95);  // a slower repair loses to t_now
    } else {
      EXPECT_TRUE(search.last_detour.empty());
    }
  }
}

TEST(ArbitrationRule, AlphaOneBehavesAsPassthroughWhenTheNewPlanIsStrictlyCheaper) {
  auto map = std::make_shared<const CostMap>(test::emptyMap(250, 50, 0.2));
  plugin::ArbitrationOptions one;
  one.alpha = 1.0;
  plugin::ArbitrationOptions pass;
  pass.always_publish_new = true;
  plugin::ArbitrationCycle a;
  plugin::ArbitrationCycle b;
  ScriptedSearch search;
  CycleResult ra;
  CycleResult rb;
  for (int k = 0; k < 6; ++k) {
    search.plan_cost = 50.0 - k;
    search.prev_cost = 50.0 - k + 0.01;  // t_now strictly cheaper every cycle
    search.plan_path = line(0, 40, 4.0 + k * 0.1);
    ASSERT_TRUE(a.run(inputAt(map, k), search, {}, one, ra).ok());
    ASSERT_TRUE(b.run(inputAt(map, k), search, {}, pass, rb).ok());
    EXPECT_NEAR(ra.selected.front().y, rb.selected.front().y, 1e-12) << k;
  }
}

TEST(ArbitrationRule, DistanceThresholdSwitchesExactlyBeyondIt) {
  auto map = std::make_shared<const CostMap>(test::emptyMap(250, 80, 0.2));
  plugin::ArbitrationOptions o;
  o.distance_threshold = 2.0;
  for (const double offset : {1.9, 2.0, 2.1}) {
    plugin::ArbitrationCycle cycle;
    ScriptedSearch search;
    CycleResult r;
    search.plan_cost = 50.0;
    ASSERT_TRUE(cycle.run(inputAt(map, 0.0), search, {}, o, r).ok());
    search.prev_cost = 40.0;  // t_prev' far cheaper: kept unless the robot is beyond the threshold
    CycleInput in = inputAt(map, 10.0);
    in.state.pose.y = 5.0 + offset;
    ASSERT_TRUE(cycle.run(in, search, {}, o, r).ok());
    EXPECT_NEAR(r.decision.distance_to_prev, offset, 1e-9);
    EXPECT_EQ(r.decision.route, offset > 2.0 ? Route::kNewBeyondDistance : Route::kPreviousKept) << offset;
  }
}

TEST(ArbitrationRule, TPrevIsTrimmedWhereTheRobotIsAlongItThroughACuspAndATurn) {
  // t_prev: 6 m east, back 3 m (the body still facing east), a quarter turn, 4 m north. The robot
  // moves along it; the reverse stretch passes through where the forward one went, so a
  // projection by position alone would jump ahead; it must not.
  auto map = std::make_shared<const CostMap>(test::emptyMap(250, 100, 0.2));
  std::vector<TrajectoryPoint> pts;
  const auto drive = [&](double x, double y, double yaw, Direction d) {
    const TrajectoryPoint a = pts.back();
    const int n = static_cast<int>(std::ceil(std::hypot(x - a.x, y - a.y) / 0.1));
    for (int k = 1; k <= n; ++k)
      pts.push_back({a.x + (x - a.x) * k / n, a.y + (y - a.y) * k / n, yaw, 0, 0, 0, 0, 0, d});
  };
  pts.push_back({10.0, 5.0, 0.0, 0, 0, 0, 0, 0, Direction::kForward});
  drive(16.0, 5.0, 0.0, Direction::kForward);
  drive(13.0, 5.0, 0.0, Direction::kReverse);
  for (int k = 1; k <= 20; ++k) {
    TrajectoryPoint p = pts.back();
    p.yaw = std::numbers::pi / 2 * k / 20;
    p.direction = Direction::kTurnInPlace;
    pts.push_back(p);
  }
  drive(13.0, 9.0, std::numbers::pi / 2, Direction::kForward);
  Trajectory plan(std::move(pts));
  plan.recomputeArcLength();
  ScriptedSearch search;
  search.plan_path = plan;
  search.plan_cost = 30.0;
  search.prev_cost = 10.0;  // t_prev' always kept
  plugin::ArbitrationOptions o;
  plugin::ArbitrationCycle cycle;
  CycleResult r;
  ASSERT_TRUE(
      cycle.run({map, {{10.0, 5.0, 0.0}, 0.0}, {13.0, 9.0, 1.57}, 1, 1, false, {}}, search, {}, o, r).ok());
  ASSERT_EQ(r.decision.route, Route::kFirstCycle);
  // Along the way: 3 m forward; 0.05 m short of the cusp (within its reach: on to the reverse
  // stretch, the robot 0.05 m into it); 1.5 m back; mid-turn; 2 m north.
  const struct {
    Pose2 at;
    double left;  // metres of t_prev' left
    int turns;    // turns in place left
  } stops[] = {{{13.0, 5.0, 0.0}, 10.0, 1},
               {{15.95, 5.0, 0.0}, 6.95, 1},
               {{14.5, 5.0, 0.0}, 5.5, 1},
               {{13.0, 5.0, 0.7}, 4.0, 1},
               {{13.0, 7.0, 1.57}, 2.0, 0}};
  for (const auto& stop : stops) {
    SCOPED_TRACE("robot at " + std::to_string(stop.at.x) + ", " + std::to_string(stop.at.y));
    ASSERT_TRUE(cycle.run({map, {stop.at, 0.0}, {13.0, 9.0, 1.57}, 1, 2, false, {}}, search, {}, o, r).ok());
    ASSERT_EQ(r.decision.route, Route::kPreviousKept);
    EXPECT_EQ(r.decision.mhd, 0.0);
    EXPECT_NEAR(r.selected.length(), stop.left, 0.06);
    EXPECT_EQ(r.selected.turnsInPlace(), stop.turns);
    EXPECT_LT(std::hypot(r.selected.front().x - stop.at.x, r.selected.front().y - stop.at.y), 0.06);
  }
}

TEST(ArbitrationRule, AdaptiveAlphaIsHighInTheOpenAndLowInClutter) {
  plugin::AdaptiveAlpha rule;
  CostMap open_map = test::emptyMap(200, 200, 0.2);
  CostMap forest = open_map;
  for (int j = 0; j < forest.height(); j += 3) {
    for (int i = 0; i < forest.width(); i += 3) forest.set(i, j, cost::kLethal);  // 11 % lethal
  }
  const Trajectory ahead = line(20, 35, 20);
  EXPECT_EQ(plugin::clutterAround(open_map, {20, 20}, &ahead, rule), 0.0);
  const double c = plugin::clutterAround(forest, {20, 20}, &ahead, rule);
  EXPECT_GT(c, 0.3);
  EXPECT_LE(c, 1.0);
}

// ---- Every arbiter plugin, from its .so, with the real KEASL search space.

class ArbiterConformance : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    loader_ = std::make_unique<host::PluginLoader>(std::vector<std::filesystem::path>{test::pluginDir()});
    auto space = loader_->createSearchSpace("keasl");
    ASSERT_TRUE(space->configure(RobotModel::warthog(), {}).ok());
    search_ = host::makeContext(space);
    auto arbiter = loader_->createArbiter(GetParam());
    const auto st = arbiter->configure({});
    ASSERT_TRUE(st.ok()) << st.toString();
    arbiter_ = host::makeContext(arbiter);
    ForestOptions f;
    f.width_m = 50;
    f.height_m = 50;
    f.seed = 41;
    f.keep_clear = {{5, 5, 3}, {45, 44, 3}, {45, 8, 3}};
    map_ = std::make_shared<const CostMap>(generateForest(f));
  }
  CycleResult cycle(const RobotState& state, const Pose2& goal, std::uint64_t goal_id,
                    const StopCondition& stop = {}) {
    CycleResult r;
    const auto st = arbiter_->runCycle({map_, state, goal, goal_id, ++n_, false, {}}, *search_, stop, r);
    EXPECT_TRUE(st.ok()) << st.toString();
    return r;
  }
  std::unique_ptr<host::PluginLoader> loader_;
  std::shared_ptr<plugin::SearchContext> search_;
  std::shared_ptr<plugin::ArbiterContext> arbiter_;
  std::shared_ptr<const CostMap> map_;
  std::uint64_t n_ = 0;
};

TEST_P(ArbiterConformance, FirstCycleGoalChangeAndReset) {
  const RobotState start{{5, 5, 0.7}, 0.0};
  auto r = cycle(start, {45, 44, 0}, 1);
  EXPECT_EQ(r.decision.route, Route::kFirstCycle);
  ASSERT_FALSE(r.selected.empty());
  EXPECT_NEAR(r.decision.cost_now, r.plan.cost, 1e-12);
  // A few metres along the published trajectory, same goal: either route, always a trajectory.
  const auto p = r.selected.interpolateAtArcLength(3.0);
  r = cycle({p.pose(), p.v}, {45, 44, 0}, 1);
  EXPECT_NE(r.decision.route, Route::kFirstCycle);
  EXPECT_NE(r.decision.route, Route::kNoPath);
  EXPECT_TRUE(r.decision.mhd_defined);
  EXPECT_GE(r.decision.mhd, 0.0);
  EXPECT_LT(r.decision.distance_to_prev, 0.5);
  // A new goal starts over.
  r = cycle({p.pose(), p.v}, {45, 8, 0}, 2);
  EXPECT_EQ(r.decision.route, Route::kFirstCycle);
  // Reset forgets t_prev.
  arbiter_->reset();
  r = cycle({p.pose(), p.v}, {45, 8, 0}, 2);
  EXPECT_EQ(r.decision.route, Route::kFirstCycle);
}

TEST_P(ArbiterConformance, KeepingThePreviousTrajectoryScoresZeroMhd) {
  const RobotState start{{5, 5, 0.7}, 0.0};
  auto first = cycle(start, {45, 44, 0}, 1);
  const auto p = first.selected.interpolateAtArcLength(2.0);
  const auto r = cycle({p.pose(), p.v}, {45, 44, 0}, 1);
  if (r.decision.route == Route::kPreviousKept) {
    EXPECT_EQ(r.decision.mhd, 0.0);
    EXPECT_LT(r.decision.cost_now, 1e9);
    EXPECT_FALSE(r.decision.cost_now < r.decision.alpha * r.decision.cost_prev_updated);
  } else {
    EXPECT_TRUE(r.decision.route == Route::kNewCheaper || r.decision.route == Route::kFirstCycle ||
                r.decision.route == Route::kNewUncompared)
        << plugin::toString(r.decision.route);
  }
}

TEST_P(ArbiterConformance, NoPathAndCancel) {
  CostMap walled = *map_;
  for (int j = 0; j < walled.height(); ++j) {
    for (int i = 120; i < 125; ++i) walled.set(i, j, cost::kLethal);
  }
  auto blocked = std::make_shared<const CostMap>(walled);
  CycleResult r;
  ASSERT_TRUE(
      arbiter_->runCycle({blocked, {{5, 5, 0.7}, 0.0}, {45, 44, 0}, 7, 1, false, {}}, *search_, {}, r).ok());
  EXPECT_EQ(r.decision.route, Route::kNoPath);
  EXPECT_TRUE(r.selected.empty());
  // A cancelled cycle right after a good one: nothing new is planned; the previous one may stand.
  auto first = cycle({{5, 5, 0.7}, 0.0}, {45, 44, 0}, 8);
  ASSERT_FALSE(first.selected.empty());
  std::atomic<bool> cancel{true};
  StopCondition stop;
  stop.cancel = &cancel;
  r = cycle({{5, 5, 0.7}, 0.0}, {45, 44, 0}, 8, stop);
  EXPECT_FALSE(r.plan.found);
  EXPECT_EQ(r.plan.stop, StopReason::kCancelled);
  if (GetParam() == "passthrough") {
    EXPECT_EQ(r.decision.route, Route::kNoPath);
  } else {
    EXPECT_EQ(r.decision.route, Route::kPreviousKept);
    EXPECT_EQ(r.decision.mhd, 0.0);
  }
}

TEST_P(ArbiterConformance, RejectsUnknownParameters) {
  auto arbiter = loader_->createArbiter(GetParam());
  const auto st = arbiter->configure({{"alfa", 0.9}});
  EXPECT_EQ(st.code, plugin::StatusCode::kInvalidArgument);
  EXPECT_NE(st.message.find("unknown parameter 'alfa'"), std::string::npos) << st.message;
}

/// The arbiters that repair t_prev' (passthrough always publishes t_now).
class RepairingArbiter : public ArbiterConformance {};

TEST_P(RepairingArbiter, AcceptsTheRepairParametersItsReadmeLists) {
  auto arbiter = loader_->createArbiter(GetParam());
  const auto ok = arbiter->configure({{"repair_when_free", true},
                                      {"repair_station_spacing", 3.0},
                                      {"repair_lateral_range", 4.0},
                                      {"repair_lateral_step", 0.2},
                                      {"repair_deviation_weight", 0.2},
                                      {"repair_approach_distance", 8.0},
                                      {"repair_rejoin_distance", 6.0}});
  EXPECT_TRUE(ok.ok()) << ok.toString();
  auto again = loader_->createArbiter(GetParam());
  const auto bad = again->configure({{"repair_lateral_range", -1.0}});
  EXPECT_EQ(bad.code, plugin::StatusCode::kInvalidArgument);
  EXPECT_NE(bad.message.find("repair_lateral_range"), std::string::npos) << bad.message;
}

INSTANTIATE_TEST_SUITE_P(Plugins, RepairingArbiter,
                         ::testing::Values("tseasl_alpha", "distance_threshold", "adaptive_alpha"));

INSTANTIATE_TEST_SUITE_P(Plugins, ArbiterConformance,
                         ::testing::Values("passthrough", "tseasl_alpha", "distance_threshold",
                                           "adaptive_alpha"));

}  // namespace
}  // namespace tseasl
