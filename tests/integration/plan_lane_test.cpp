// The one-shot Plan call against a real server: its own bounded lane on the worker pool (a burst
// is refused with RESOURCE_EXHAUSTED, and the robots' cycles go on), stopped when its call is
// cancelled, not run when it waited too long, refused while the server drains.
#include "integration_support.hpp"

#include "tseasl/api/convert.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <thread>
#include <vector>

namespace tseasl::test {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

v1::PlanRequest planRequest(const std::string& profile) {
  static const CostMap map = smallForest(3);
  v1::PlanRequest req;
  req.set_profile(profile);
  api::toMessage(map, *req.mutable_map());
  api::toMessage(smallForestStart(), *req.mutable_start());
  api::toMessage(smallForestGoal(), *req.mutable_goal());
  return req;
}

double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

TEST(PlanLane, ABurstOfPlanCallsIsRefusedBeyondTheLaneAndTheRobotsCyclesGoOn) {
  ServerProcess server(testConfig("plan_lane.yaml"));
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  auto robot = c.navigate("steady", "default");
  sendWorld(*robot, smallForest(5), smallForestStart(), smallForestGoal());
  ASSERT_TRUE(robot->waitFor(robot->requestCycle(), 30s).ok());
  // Eight 600 ms Plan calls at once on one thread with two places in the lane: one runs, two
  // wait, the rest are refused at once.
  std::vector<std::future<client::CallStatus>> calls;
  for (int k = 0; k < 8; ++k) {
    calls.push_back(std::async(std::launch::async, [&] {
      v1::PlanResponse res;
      return c.plan(planRequest("stubborn"), res, 20s);
    }));
  }
  std::this_thread::sleep_for(100ms);
  // The robot's cycles take turns with the Plan calls: each waits for at most the one running.
  for (int k = 0; k < 3; ++k) {
    const auto t0 = Clock::now();
    const auto r = robot->waitFor(robot->requestCycle(), 30s);
    EXPECT_TRUE(r.ok()) << r.status.toString();
    EXPECT_LT(msSince(t0), 3000.0) << "not queued behind every Plan call";
  }
  int ok = 0, refused = 0;
  for (auto& f : calls) {
    const auto st = f.get();
    if (st.ok()) ++ok;
    if (st.code == grpc::StatusCode::RESOURCE_EXHAUSTED) {
      ++refused;
      EXPECT_NE(st.message.find("server.max_queued_plans"), std::string::npos) << st.message;
    }
  }
  EXPECT_EQ(ok + refused, 8);
  EXPECT_GE(refused, 4);
  EXPECT_GE(ok, 2);
  EXPECT_TRUE(server.running());
}

TEST(PlanLane, ACancelledPlanCallStopsItsSearchAndFreesTheWorker) {
  ServerProcess server(testConfig("plan_lane.yaml"));
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  // A 10 s search without a deadline whose client cancels it after 300 ms: the server hears of
  // it, the search stops, and the only worker is free for the next call.
  auto stub = v1::Planner::NewStub(c.channel());
  grpc::ClientContext ctx;
  v1::PlanResponse res;
  const auto req = planRequest("polite");
  auto call = std::async(std::launch::async, [&] { return stub->Plan(&ctx, req, &res); });
  std::this_thread::sleep_for(300ms);
  ctx.TryCancel();
  EXPECT_EQ(call.get().error_code(), grpc::StatusCode::CANCELLED);
  const auto t1 = Clock::now();
  v1::PlanResponse next;
  const auto st = c.plan(planRequest("default"), next, 30s);
  ASSERT_TRUE(st.ok()) << st.toString();
  EXPECT_TRUE(next.search().found());
  EXPECT_LT(msSince(t1), 5000.0) << "the cancelled search let the worker go";
}

TEST(PlanLane, APlanCallThatWaitedTooLongIsNotRun) {
  ServerProcess server(testConfig("plan_lane.yaml"));
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  // A search that holds the only worker for 2 s: the call behind it waits longer than the 1.5 s
  // queue timeout and is answered without being planned.
  auto busy = std::async(std::launch::async, [&] {
    v1::PlanResponse res;
    auto req = planRequest("polite");
    req.set_deadline_ms(2000.0);  // stops at 2 s: the worker is busy until then
    return c.plan(req, res, 20s);
  });
  std::this_thread::sleep_for(100ms);
  v1::PlanResponse res;
  const auto t0 = Clock::now();
  const auto st = c.plan(planRequest("default"), res, 20s);
  EXPECT_EQ(st.code, grpc::StatusCode::DEADLINE_EXCEEDED) << st.toString();
  EXPECT_NE(st.message.find("server.plan_queue_timeout_ms"), std::string::npos) << st.message;
  EXPECT_LT(msSince(t0), 4000.0) << "answered when the worker came free, without planning";
  EXPECT_TRUE(busy.get().ok());
  EXPECT_TRUE(server.running());
}

}  // namespace
}  // namespace tseasl::test
