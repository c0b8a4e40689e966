// Skid-steer planning, both lattices loaded from their .so files: every boxed-in query of
// tests/support/skid_steer_queries.hpp (starts facing a tree less than 1 m ahead, facing the map
// edge, at the end of a dead-end pocket, the goal behind) is solved, each trajectory checked pose
// by pose and along every turn's sweep and against the robot's limits; the forward-only setting
// (robot model or request) still finds no path where no forward motion leaves the start.
#include "skid_steer_queries.hpp"
#include "test_support.hpp"
#include "tseasl/core/pure_pursuit.hpp"
#include "tseasl/host/plugin_loader.hpp"
#include "tseasl/plugin/arbiter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace tseasl {
namespace {

using plugin::PlanRequest;
using plugin::PlanResult;

const std::vector<test::SkidQuery>& queries() {
  static const auto q = test::skidSteerQueries(test::sharedData(""));
  return q;
}

/// Checks a trajectory against the map (pose by pose, and every turn in place swept at 0.005 rad,
/// from the robot's pose as MarginExit allows) and against the
/// robot's limits: speeds by direction, at rest at every cusp and at the end, curvature, yaw rate,
/// acceleration, time and distance never decreasing, turns in place that stay where they are.
void expectFollowable(const Trajectory& t, const CostMap& map, const RobotModel& robot) {
  ASSERT_GE(t.size(), 2U);
  const CollisionChecker checker(std::make_shared<const CostMap>(map), robot, UnknownCellPolicy{});
  MarginExit margin(checker);
  const double tol = 1e-6;
  int blocked = 0;
  std::string where;  // the blocked poses, for the failure message
  const auto check = [&](const Pose2& pose, std::size_t k, const char* what) {
    if (!margin.blocked(pose)) return 0;
    where += " " + std::string(what) + "@" + std::to_string(k) + "(" + toString(t.points[k].direction) + " " +
             std::to_string(pose.x) + "," + std::to_string(pose.y) + "," + std::to_string(pose.yaw) + ")";
    return 1;
  };
  for (std::size_t k = 0; k < t.size(); ++k) {
    const auto& p = t.points[k];
    if (k > 0) {
      const auto& q = t.points[k - 1];
      if (p.direction == Direction::kTurnInPlace) {
        const double delta = normalizeAngle(p.yaw - q.yaw);
        const int n = std::max(1, static_cast<int>(std::ceil(std::abs(delta) / 0.005)));
        for (int i = 1; i < n; ++i)
          blocked += check({q.x, q.y, normalizeAngle(q.yaw + delta * i / n)}, k, "sweep");
        EXPECT_NEAR(p.x, q.x, 1e-9) << "a turn in place stays where it is, point " << k;
        EXPECT_NEAR(p.y, q.y, 1e-9);
        EXPECT_NEAR(p.s, q.s, 1e-9);
        EXPECT_EQ(p.v, 0.0);
        EXPECT_LE(std::abs(p.omega), robot.max_yaw_rate + tol);
      } else {
        const double ds = p.s - q.s;
        EXPECT_GE(ds, -1e-12) << "distance travelled never decreases, point " << k;
        if (p.direction == Direction::kForward) {
          EXPECT_GE(p.v, -tol) << "point " << k;
          EXPECT_LE(p.v, robot.max_speed + tol);
        } else {
          EXPECT_LE(p.v, tol) << "negative in reverse, point " << k;
          EXPECT_GE(p.v, -robot.reverse.max_speed - tol);
        }
        EXPECT_LE(std::abs(p.kappa), robot.maxCurvature() + 1e-3);
        EXPECT_LE(p.v * p.v * std::abs(p.kappa), robot.max_lateral_accel + 1e-3);
        if (q.direction == p.direction || k == 1) {
          EXPECT_LE(p.v * p.v - q.v * q.v, 2 * robot.max_accel * ds + tol);
          EXPECT_GE(p.v * p.v - q.v * q.v, -2 * robot.max_decel * ds - tol);
        }
      }
      EXPECT_GE(p.t, q.t - 1e-12) << "time never decreases, point " << k;
    }
    blocked += check(p.pose(), k, "point");
    // A cusp: the robot stands still where one motion ends and the next begins.
    if (k > 0 && k + 1 < t.size() && t.points[k + 1].direction != p.direction) {
      EXPECT_NEAR(p.v, 0.0, 1e-9) << "at rest at the cusp at point " << k;
    }
  }
  EXPECT_EQ(blocked, 0) << "poses in collision:" << where << " of " << t.size() << " points";
  EXPECT_DOUBLE_EQ(t.back().v, 0.0);
}

class SkidSteer : public ::testing::TestWithParam<std::string> {
 protected:
  std::shared_ptr<plugin::SearchContext> planner(const RobotModel& robot) {
    loaders_.push_back(
        std::make_unique<host::PluginLoader>(std::vector<std::filesystem::path>{test::pluginDir()}));
    auto space = loaders_.back()->createSearchSpace(GetParam());
    // Plans to eps = 1 on any machine (the result does not depend on its speed).
    const auto st = space->configure(robot, {{"time_budget_ms", 3.6e6}});
    EXPECT_TRUE(st.ok()) << st.toString();
    return host::makeContext(space);
  }
  std::vector<std::unique_ptr<host::PluginLoader>> loaders_;
};

TEST_P(SkidSteer, SolvesEveryBoxedInQueryWithTrajectoriesTheRobotCanFollow) {
  ASSERT_GE(queries().size(), 24U);
  const RobotModel robot = RobotModel::warthog();
  auto ctx = planner(robot);
  int reversing = 0, turning = 0;
  for (const auto& q : queries()) {
    SCOPED_TRACE(q.name);
    PlanResult r;
    const auto st = ctx->plan({q.map, {q.start, 0.0}, q.goal, false, {}}, {}, r);
    ASSERT_TRUE(st.ok()) << st.toString();
    ASSERT_TRUE(r.found) << "no path (stop: " << toString(r.stop) << ")";
    expectFollowable(r.trajectory, *q.map, robot);
    EXPECT_LE(std::hypot(r.trajectory.back().x - q.goal.x, r.trajectory.back().y - q.goal.y), 1.0 + 1e-9);
    PathEvaluation check;
    ASSERT_TRUE(ctx->evaluate({q.map, r.trajectory, 0.0}, check).ok());
    EXPECT_TRUE(check.collision_free);
    EXPECT_NEAR(check.cost, r.cost, 1e-6) << "the plan's cost is its evaluation's";
    reversing += r.trajectory.reverseLength() > 0.0 ? 1 : 0;
    turning += r.trajectory.turnsInPlace() > 0 ? 1 : 0;
    if (q.forward_must_fail) {
      EXPECT_FALSE(r.trajectory.forwardOnly()) << "it had to back out or turn";
    }
  }
  EXPECT_GT(reversing, 0);
  EXPECT_GT(turning, 0);
}

TEST_P(SkidSteer, TheForwardOnlySettingStillFindsNoPathWhereNoForwardMotionLeavesTheStart) {
  // Both ways of asking for forward-only plans: the robot model, and a request from a client that
  // cannot follow reverse motion or turns (on a planner configured with both).
  auto forward = planner(RobotModel::warthog().forwardOnly());
  auto skid = planner(RobotModel::warthog());
  int must = 0;
  for (const auto& q : queries()) {
    if (!q.forward_must_fail) continue;
    SCOPED_TRACE(q.name);
    ++must;
    PlanResult a;
    ASSERT_TRUE(forward->plan({q.map, {q.start, 0.0}, q.goal, false, {}}, {}, a).ok());
    EXPECT_FALSE(a.found);
    EXPECT_TRUE(a.no_path);
    PlanResult b;
    PlanRequest req{q.map, {q.start, 0.0}, q.goal, false, {}};
    req.motions = {false, false};
    ASSERT_TRUE(skid->plan(req, {}, b).ok());
    EXPECT_FALSE(b.found);
    EXPECT_TRUE(b.no_path);
  }
  EXPECT_GE(must, 10);
}

TEST_P(SkidSteer, ARequestForOneMotionGetsNoOther) {
  auto skid = planner(RobotModel::warthog());
  int solved = 0;
  for (const auto& q : queries()) {
    if (q.kind != "pocket") continue;
    SCOPED_TRACE(q.name);
    for (const MotionFilter only : {MotionFilter{true, false}, MotionFilter{false, true}}) {
      PlanRequest req{q.map, {q.start, 0.0}, q.goal, false, {}};
      req.motions = only;
      PlanResult r;
      ASSERT_TRUE(skid->plan(req, {}, r).ok());
      if (!r.found) continue;  // a turn alone cannot leave some pockets
      ++solved;
      if (!only.reverse) {
        EXPECT_EQ(r.trajectory.reverseLength(), 0.0);
      }
      if (!only.turn_in_place) {
        EXPECT_EQ(r.trajectory.turnsInPlace(), 0);
      }
    }
  }
  EXPECT_GE(solved, 5) << "reverse alone gets out of every pocket";
}

TEST_P(SkidSteer, AMovingRobotGoesOnTheWayItMovesUntilItHasStopped) {
  // A robot cannot change direction where it is while it moves: its plan begins the way it moves,
  // at its speed, and any cusp or turn comes after it has braked (else it would overshoot what the
  // plan avoids). Backing out of a pocket at 0.8 m/s, and driving at 1.8 m/s into one.
  auto skid = planner(RobotModel::warthog());
  const RobotModel robot = RobotModel::warthog();
  int checked = 0;
  for (const auto& q : queries()) {
    for (const double speed : {-0.8, 1.8}) {
      SCOPED_TRACE(q.name + " at " + std::to_string(speed) + " m/s");
      PlanResult r;
      ASSERT_TRUE(skid->plan({q.map, {q.start, speed}, q.goal, false, {}}, {}, r).ok());
      if (!r.found) continue;  // braking from 1.8 m/s may hit what is ahead
      ++checked;
      expectFollowable(r.trajectory, *q.map, robot);
      const Trajectory& t = r.trajectory;
      EXPECT_EQ(t.points[1].direction, speed > 0.0 ? Direction::kForward : Direction::kReverse);
      // The plain lattice starts at the lattice state the pose snaps to, at the same speed; KEASL
      // at the robot's exact speed (the profile starts from it unless a cap is lower).
      EXPECT_NEAR(t.front().v, speed, 1e-9);
      const auto first = t.segments().front();
      EXPECT_GE(t.points[first.last].s - t.points[first.first].s,
                speed * speed / (2.0 * robot.max_decel) - 1e-6)
          << "the first stretch is at least the braking distance";
    }
  }
  EXPECT_GE(checked, 25);
}

TEST_P(SkidSteer, TseaslGuidesARobotOutOfAPocketThroughItsCuspsAndTurns) {
  // The robot follows its guidance for a second a cycle, backing out of a pocket or turning in it
  // and driving on, collision-free; kept guidance (on most cycles) starts where the robot is along
  // it (t_prev' trimmed at its progress, never across a cusp it has not reached) with MHD 0.
  // Planned with the default configuration's 0.1 m padding for tracking error; the robot's body
  // must stay clear.
  host::PluginLoader loader({test::pluginDir()});
  auto space = loader.createSearchSpace(GetParam());
  RobotModel padded = RobotModel::warthog();
  padded.padFootprint(0.1);
  ASSERT_TRUE(space->configure(padded, {{"time_budget_ms", 3.6e6}}).ok());
  auto search = host::makeContext(space);
  auto arbiter = loader.createArbiter("tseasl_alpha");
  ASSERT_TRUE(arbiter->configure({}).ok());
  auto cycle = host::makeContext(arbiter);
  int pockets = 0;
  for (const auto& q : queries()) {
    if (q.kind != "pocket") continue;
    SCOPED_TRACE(q.name);
    ++pockets;
    cycle->reset();
    PurePursuit tracker(RobotModel::warthog());
    RobotState state{q.start, 0.0};
    const CollisionChecker checker(q.map, RobotModel::warthog(), UnknownCellPolicy{});
    bool manoeuvred = false;
    int kept = 0;
    for (std::uint64_t n = 1; n <= 14; ++n) {
      plugin::CycleResult r;
      const auto st = cycle->runCycle({q.map, state, q.goal, 1, n, false, {}}, *search, {}, r);
      ASSERT_TRUE(st.ok()) << "cycle " << n << ": " << st.toString();
      ASSERT_FALSE(r.selected.empty());
      if (r.decision.route == plugin::Route::kPreviousKept) {
        ++kept;
        EXPECT_EQ(r.decision.mhd, 0.0) << "cycle " << n;
        EXPECT_LT(r.decision.distance_to_prev, 0.3) << "cycle " << n;
        // The kept guidance starts where the robot is along it.
        EXPECT_LT(std::hypot(r.selected.front().x - state.pose.x, r.selected.front().y - state.pose.y), 0.3);
      }
      tracker.follow(r.selected);
      for (int k = 0; k < 20; ++k) {
        const RobotState next = tracker.step(state, 0.05);
        const bool spun =
            std::abs(next.speed) < 1e-9 && std::abs(normalizeAngle(next.pose.yaw - state.pose.yaw)) > 1e-3;
        manoeuvred = manoeuvred || next.speed < -0.2 || spun;
        state = next;
        ASSERT_FALSE(checker.inCollision(state.pose)) << "cycle " << n << " step " << k;
      }
    }
    EXPECT_TRUE(manoeuvred) << "it backed out or turned in place";
    EXPECT_GT(std::hypot(state.pose.x - q.start.x, state.pose.y - q.start.y), 3.5) << "out of the pocket";
    EXPECT_GE(kept, 6) << "the guidance was kept on most cycles";
  }
  EXPECT_GE(pockets, 5);
}

INSTANTIATE_TEST_SUITE_P(Plugins, SkidSteer, ::testing::Values("state_lattice", "keasl"));

}  // namespace
}  // namespace tseasl
