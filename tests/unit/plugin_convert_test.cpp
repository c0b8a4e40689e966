// The plugin SDK's results to messages and back: what the CLI prints for a server's Plan answer
// is what offline planning gives.
#include "tseasl/api/plugin_convert.hpp"

#include "tseasl/api/convert.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace tseasl::api {
namespace {

TEST(PluginConvert, APlanResultSurvivesTheWireIncludingInfiniteEpsAndTheSearchSets) {
  plugin::PlanResult in;
  in.found = true;
  in.cost = 42.5;
  in.final_eps = 1.0;
  in.stop = StopReason::kDeadline;
  in.expansions = 1234;
  in.first_solution_ms = 3.5;
  in.planning_ms = 17.25;
  in.heuristic_ms = 4.0;
  in.solutions = {{3.0, 50.0, 100, 2.0}, {1.0, 42.5, 1234, 17.0}};
  in.open_nodes = {{1.0, 2.0}, {3.0, 4.0}};
  in.closed_nodes = {{5.0, 6.0}};
  TrajectoryPoint p;
  p.x = 1.0;
  p.y = 2.0;
  p.v = 0.5;
  in.trajectory.points = {p, p};
  in.trajectory.points[1].x = 2.0;
  v1::PlanResponse response;
  toMessage(in, *response.mutable_search());
  toMessage(in.trajectory, *response.mutable_trajectory());
  response.set_cost(in.cost);
  const plugin::PlanResult out = planResultFromMessage(response);
  EXPECT_TRUE(out.found);
  EXPECT_DOUBLE_EQ(out.cost, 42.5);
  EXPECT_DOUBLE_EQ(out.final_eps, 1.0);
  EXPECT_EQ(out.stop, StopReason::kDeadline);
  EXPECT_EQ(out.expansions, 1234U);
  EXPECT_DOUBLE_EQ(out.planning_ms, 17.25);
  ASSERT_EQ(out.solutions.size(), 2U);
  EXPECT_DOUBLE_EQ(out.solutions[0].eps, 3.0);
  EXPECT_EQ(out.solutions[1].expansions, 1234U);
  EXPECT_EQ(out.open_nodes.size(), 2U);
  EXPECT_EQ(out.closed_nodes.size(), 1U);
  ASSERT_EQ(out.trajectory.size(), 2U);
  EXPECT_DOUBLE_EQ(out.trajectory.points[1].x, 2.0);

  plugin::PlanResult none;  // no solution: eps infinite both ways
  none.no_path = true;
  v1::PlanResponse empty;
  toMessage(none, *empty.mutable_search());
  EXPECT_EQ(empty.search().final_eps(), 0.0) << "infinity travels as 0";
  const plugin::PlanResult back = planResultFromMessage(empty);
  EXPECT_FALSE(back.found);
  EXPECT_TRUE(back.no_path);
  EXPECT_EQ(back.final_eps, std::numeric_limits<double>::infinity());
}

TEST(PluginConvert, TheDecisionCarriesItsNewFields) {
  plugin::Decision d;
  d.route = plugin::Route::kNewUncompared;
  d.prev_evaluated = false;
  d.repair_error_code = "INTERNAL";
  d.repair_error = "broken";
  v1::Decision m;
  toMessage(d, m);
  EXPECT_EQ(m.route(), v1::ROUTE_NEW_UNCOMPARED);
  EXPECT_STREQ(routeName(m.route()), "new_uncompared");
  EXPECT_FALSE(m.prev_evaluated());
  EXPECT_EQ(m.repair_error_code(), "INTERNAL");
  EXPECT_EQ(m.repair_error(), "broken");
}

}  // namespace
}  // namespace tseasl::api
