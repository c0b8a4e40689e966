// A real server, real plugins, real gRPC: sessions over several cycles, every profile of the
// default configuration, many robots at once, replacement, plugin failures, health, draining.

#include "integration_support.hpp"

#include <atomic>
#include <cmath>
#include <future>

namespace tseasl::test {
namespace {

using namespace std::chrono_literals;

TEST(Server, ARobotGetsTheSkidSteerMotionsItSaysItCanFollowAndOlderOnesForwardOnlyPlans) {
  ServerProcess server(defaultConfig());
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  // 1 m from the west edge facing it, the goal behind: no forward motion leaves the pose.
  CostMap map = smallForest(3);
  const RobotState start{{1.2, 20.0, 3.14159}, 0.0};
  auto old = c.navigate("older", "default");  // says nothing: forward-only plans
  EXPECT_FALSE(old->helloAck().motions().reverse());
  EXPECT_FALSE(old->helloAck().motions().turn_in_place());
  sendWorld(*old, map, start, smallForestGoal());
  auto a = old->cycle();
  ASSERT_TRUE(a.ok()) << a.status.toString();
  EXPECT_EQ(a.result.decision().route(), v1::ROUTE_NO_PATH);
  auto skid = c.navigate("skid", "default", {{true, true}});
  EXPECT_TRUE(skid->helloAck().motions().reverse());
  EXPECT_TRUE(skid->helloAck().motions().turn_in_place());
  sendWorld(*skid, map, start, smallForestGoal());
  auto b = skid->cycle();
  ASSERT_TRUE(b.ok()) << b.status.toString();
  EXPECT_EQ(b.result.decision().route(), v1::ROUTE_FIRST_CYCLE);
  const Trajectory t = api::fromMessage(b.result.selected());
  ASSERT_GT(t.size(), 2U);
  EXPECT_FALSE(t.forwardOnly()) << "it turns in place or backs away from the edge first";
  EXPECT_EQ(b.result.selected().points(1).direction() == v1::DIRECTION_FORWARD, false);
  // Only what it says: turns but no reverse (a little farther from the edge, where the turn fits).
  auto turner = c.navigate("turner", "default", {{false, true}});
  EXPECT_FALSE(turner->helloAck().motions().reverse());
  sendWorld(*turner, map, {{1.7, 20.0, 3.14159}, 0.0}, smallForestGoal());
  auto d = turner->cycle();
  ASSERT_TRUE(d.ok()) << d.status.toString();
  ASSERT_EQ(d.result.decision().route(), v1::ROUTE_FIRST_CYCLE);
  EXPECT_EQ(api::fromMessage(d.result.selected()).reverseLength(), 0.0);
  EXPECT_GE(api::fromMessage(d.result.selected()).turnsInPlace(), 1);
}

TEST(Server, FullSessionOverSeveralCyclesWithPatches) {
  ServerProcess server(defaultConfig());
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  auto s = c.navigate("warthog-1", "default");
  EXPECT_EQ(s->helloAck().profile(), "default");
  EXPECT_EQ(s->helloAck().search_space(), "keasl");
  EXPECT_EQ(s->helloAck().arbiter(), "tseasl");

  CostMap map = smallForest(7);
  sendWorld(*s, map, smallForestStart(), smallForestGoal());
  auto first = s->cycle();
  ASSERT_TRUE(first.ok()) << first.status.toString();
  EXPECT_EQ(first.result.cycle(), 1u);
  EXPECT_EQ(first.result.decision().route(), v1::ROUTE_FIRST_CYCLE);
  EXPECT_FALSE(first.result.decision().mhd_defined());
  ASSERT_GT(first.result.selected().points_size(), 2);
  EXPECT_NEAR(first.result.selected().points(0).x(), 4.0, 1e-6);
  EXPECT_TRUE(first.result.search().found());
  EXPECT_EQ(first.result.map_version(), 1u);

  v1::Trajectory followed = first.result.selected();
  for (int k = 2; k <= 6; ++k) {
    // The robot drives one second along what it follows and sees a 50 x 50 patch change.
    const RobotState state = stateAfter(followed, 1.0);
    MapPatch patch = map.extractPatch(100, 100, 50, 50);
    if (k == 4) {
      // A new obstacle well off the route, so that the cycle still finds one.
      for (int j = 0; j < 5; ++j)
        for (int i = 0; i < 5; ++i) patch.cells[static_cast<std::size_t>(j * 50 + i)] = cost::kLethal;
    }
    map.applyPatch(patch);
    client::CycleOutcome out;
    if (k % 2 == 0) {
      // Patch and state as messages of their own ...
      ASSERT_TRUE(s->sendPatch(patch).ok());
      ASSERT_TRUE(s->sendState(state).ok());
      out = s->cycle();
    } else {
      // ... or carried by the cycle request: the same session state either way.
      out = s->cycleWith(&patch, state);
    }
    ASSERT_TRUE(out.ok()) << "cycle " << k << ": " << out.status.toString();
    EXPECT_EQ(out.result.cycle(), static_cast<std::uint64_t>(k));
    EXPECT_EQ(out.result.map_version(), static_cast<std::uint64_t>(k));
    const auto& d = out.result.decision();
    EXPECT_NE(d.route(), v1::ROUTE_FIRST_CYCLE) << "the goal did not change";
    EXPECT_NE(d.route(), v1::ROUTE_NO_PATH);
    EXPECT_TRUE(d.mhd_defined());
    EXPECT_GE(d.mhd(), 0.0);
    EXPECT_GT(d.cost_now(), 0.0);
    EXPECT_GT(d.cost_prev_updated(), 0.0);
    EXPECT_DOUBLE_EQ(d.alpha(), 0.95);
    ASSERT_GT(out.result.selected().points_size(), 1);
    // The selected trajectory starts at the robot.
    EXPECT_NEAR(out.result.selected().points(0).x(), state.pose.x, 0.5);
    EXPECT_NEAR(out.result.selected().points(0).y(), state.pose.y, 0.5);
    followed = out.result.selected();
  }
  EXPECT_TRUE(s->close().ok());
}

TEST(Server, TheGroundsShapeTravelsOverTheWireAndKeaslPlansOnIt) {
  ServerProcess server(defaultConfig());
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  auto s = c.navigate("hill-1", "default");  // keasl under TSEASL
  // The forest on a slope of 12 degrees rising towards +x: heading for the goal is a climb.
  CostMap map = smallForest(7);
  std::vector<float> z(map.cells().size());
  const double grade = std::tan(12.0 * M_PI / 180.0);
  for (int j = 0; j < map.height(); ++j)
    for (int i = 0; i < map.width(); ++i)
      z[map.index(i, j)] = static_cast<float>(50.0 + grade * map.cellCenter(i, j).x());
  map.setElevation(z);
  sendWorld(*s, map, smallForestStart(), smallForestGoal());
  auto first = s->cycle();
  ASSERT_TRUE(first.ok()) << first.status.toString();
  const Trajectory t = api::fromMessage(first.result.selected());
  ASSERT_GT(t.size(), 10U);
  double pitch = 0.0;
  for (const auto& p : t.points) pitch = std::min(pitch, p.pitch);
  EXPECT_LT(pitch, -0.5 * std::atan(grade)) << "the plan climbs, nose up";
  // A patch that brings its block's elevation: a 2 m wall of ground across the way, far too steep
  // at any heading, makes the route go round it as it would round an obstacle.
  MapPatch patch = map.extractPatch(90, 0, 10, 200);
  for (auto& v : patch.elevation) v += 2.0F;
  ASSERT_TRUE(s->sendPatch(patch).ok());
  auto second = s->cycleWith(nullptr, stateAfter(first.result.selected(), 0.0));
  ASSERT_TRUE(second.ok()) << second.status.toString();
  EXPECT_EQ(second.result.map_version(), 2u);
  EXPECT_EQ(second.result.decision().route(), v1::ROUTE_NO_PATH)
      << "a step all along the map: nothing gets over it";
  EXPECT_TRUE(s->close().ok());
}

TEST(Server, EveryProfileOfTheDefaultConfigPlansOverGrpc) {
  ServerProcess server(defaultConfig());
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  v1::ListProfilesResponse list;
  ASSERT_TRUE(c.listProfiles(list).ok());
  std::vector<std::string> names;
  for (const auto& p : list.profiles()) names.push_back(p.name());
  EXPECT_EQ(names, (std::vector<std::string>{"default", "keasl_baseline", "lattice_baseline", "regional",
                                             "tseasl_adaptive", "tseasl_distance_threshold"}));
  EXPECT_EQ(list.plugins_size(), 7);  // 3 search spaces + 4 arbiters
  for (const auto& p : list.plugins()) {
    EXPECT_FALSE(p.file().empty()) << p.id();
    if (p.id() == "tseasl") {
      const auto alpha = std::find_if(p.parameters().begin(), p.parameters().end(),
                                      [](const v1::Parameter& q) { return q.name() == "alpha"; });
      ASSERT_NE(alpha, p.parameters().end());
      EXPECT_EQ(alpha->value(), "0.95");
    }
  }

  const CostMap map = smallForest(11);
  for (const auto& name : names) {
    SCOPED_TRACE(name);
    auto s = c.navigate("robot-" + name, name);
    sendWorld(*s, map, smallForestStart(), smallForestGoal());
    auto out = s->cycle();
    ASSERT_TRUE(out.ok()) << out.status.toString();
    EXPECT_EQ(out.result.decision().route(), v1::ROUTE_FIRST_CYCLE);
    EXPECT_GT(out.result.selected().points_size(), 2);

    v1::PlanRequest req;
    req.set_profile(name);
    api::toMessage(map, *req.mutable_map());
    api::toMessage(smallForestStart(), *req.mutable_start());
    api::toMessage(smallForestGoal(), *req.mutable_goal());
    v1::PlanResponse res;
    auto st = c.plan(req, res);
    ASSERT_TRUE(st.ok()) << st.toString();
    EXPECT_TRUE(res.search().found());
    EXPECT_TRUE(res.collision_free());
    EXPECT_GT(res.cost(), 0.0);
    EXPECT_EQ(res.search_space(), list.profiles(static_cast<int>(&name - names.data())).search_space());
  }
}

/// Three cycles of one robot in its own world: the trajectories it is sent.
std::vector<v1::Trajectory> driveThreeCycles(client::Client& c, int robot) {
  std::vector<v1::Trajectory> out;
  auto s = c.navigate("robot-" + std::to_string(robot), "default");
  const Pose2 goal{36.0, 10.0 + robot, 0.0};
  const CostMap map = smallForest(100 + static_cast<std::uint64_t>(robot), 0.06, goal);
  sendWorld(*s, map, smallForestStart(), goal);
  RobotState state = smallForestStart();
  for (int k = 0; k < 3; ++k) {
    auto r = s->cycle({}, 120s);
    if (!r.ok()) {
      ADD_FAILURE() << "robot " << robot << " cycle " << k << ": " << r.status.toString();
      return out;
    }
    // Reproducible only when the search completes: not stopped by a deadline.
    EXPECT_EQ(r.result.search().stop_reason(), "none") << "robot " << robot;
    out.push_back(r.result.selected());
    state = stateAfter(r.result.selected(), 1.0);
    EXPECT_TRUE(s->sendState(state).ok());
  }
  EXPECT_TRUE(s->close().ok());
  return out;
}

TEST(Server, SixteenRobotsAtOnceGetWhatEachGetsAlone) {
  ServerProcess server(defaultConfig());
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  constexpr int kRobots = 16;
  std::vector<std::vector<v1::Trajectory>> alone;
  for (int r = 0; r < kRobots; ++r) alone.push_back(driveThreeCycles(c, r));

  std::vector<std::future<std::vector<v1::Trajectory>>> together;
  for (int r = 0; r < kRobots; ++r)
    together.push_back(std::async(std::launch::async, [&c, r] { return driveThreeCycles(c, r); }));
  for (int r = 0; r < kRobots; ++r) {
    const auto got = together[static_cast<std::size_t>(r)].get();
    const auto& want = alone[static_cast<std::size_t>(r)];
    ASSERT_EQ(got.size(), want.size()) << "robot " << r;
    for (std::size_t k = 0; k < got.size(); ++k) {
      ASSERT_EQ(got[k].points_size(), want[k].points_size()) << "robot " << r << " cycle " << k;
      for (int i = 0; i < got[k].points_size(); ++i) {
        EXPECT_EQ(got[k].points(i).x(), want[k].points(i).x())
            << "robot " << r << " cycle " << k << " point " << i;
        EXPECT_EQ(got[k].points(i).y(), want[k].points(i).y());
        EXPECT_EQ(got[k].points(i).v(), want[k].points(i).v());
      }
    }
  }
}

TEST(Server, ASecondHelloForTheSameRobotReplacesTheOlderStream) {
  ServerProcess server(defaultConfig());
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  auto older = c.navigate("twin", "default");
  EXPECT_FALSE(older->helloAck().replaced_previous());
  auto newer = c.navigate("twin", "keasl_baseline");
  EXPECT_TRUE(newer->helloAck().replaced_previous());
  const auto end = older->waitEnded(10s);
  ASSERT_TRUE(end.has_value());
  EXPECT_EQ(end->code, grpc::StatusCode::ABORTED);
  EXPECT_NE(end->message.find("twin"), std::string::npos) << end->message;
  // The newer session works.
  sendWorld(*newer, smallForest(3), smallForestStart(), smallForestGoal());
  EXPECT_TRUE(newer->cycle().ok());
}

TEST(Server, RequestsFasterThanPlanningAreCoalescedLatestWins) {
  ServerProcess server(testConfig("faulty.yaml"));
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  auto s = c.navigate("hasty", "slow");  // every cycle takes 700 ms
  sendWorld(*s, smallForest(5), smallForestStart(), smallForestGoal());
  const auto a = s->requestCycle();
  std::this_thread::sleep_for(100ms);  // the first is running
  s->requestCycle();
  s->requestCycle();
  const auto d = s->requestCycle();
  auto first = s->waitFor(a, 10s);
  ASSERT_TRUE(first.ok()) << first.status.toString();
  EXPECT_EQ(first.result.cycle(), 1u);
  EXPECT_EQ(first.result.coalesced(), 0u);
  auto last = s->waitFor(d, 10s);
  ASSERT_TRUE(last.ok()) << last.status.toString();
  EXPECT_EQ(last.result.cycle(), 2u) << "the three waiting requests become one cycle";
  EXPECT_EQ(last.result.coalesced(), 2u);
  EXPECT_FALSE(s->next(500ms).has_value()) << "nothing else is answered";
}

TEST(Server, APluginThatThrowsFailsItsCycleAndNothingElse) {
  ServerProcess server(testConfig("faulty.yaml"));
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  auto healthy = c.navigate("healthy", "default");
  auto broken = c.navigate("broken", "throws");
  const CostMap map = smallForest(9);
  sendWorld(*healthy, map, smallForestStart(), smallForestGoal());
  sendWorld(*broken, map, smallForestStart(), smallForestGoal());
  for (int k = 0; k < 2; ++k) {
    auto bad = broken->cycle();
    EXPECT_EQ(bad.status.code, grpc::StatusCode::INTERNAL);
    EXPECT_NE(bad.status.message.find("boom in plan"), std::string::npos) << bad.status.message;
    EXPECT_NE(bad.status.message.find("throws"), std::string::npos)
        << "names the profile: " << bad.status.message;
    auto good = healthy->cycle();
    EXPECT_TRUE(good.ok()) << good.status.toString();
  }
  EXPECT_FALSE(broken->ended().has_value()) << "the failing session goes on";
}

TEST(Server, APluginThatOverrunsTheDeadlineFailsTheCycleWithDeadlineExceeded) {
  ServerProcess server(testConfig("faulty.yaml"));
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  auto s = c.navigate("late", "slow");
  sendWorld(*s, smallForest(5), smallForestStart(), smallForestGoal());
  client::CycleOptions o;
  o.deadline_ms = 100.0;  // the plugin sleeps 700 ms; the grace is 250 ms
  auto out = s->cycle(o);
  EXPECT_EQ(out.status.code, grpc::StatusCode::DEADLINE_EXCEEDED) << out.status.toString();
  EXPECT_NE(out.status.message.find("overran"), std::string::npos) << out.status.message;
  // Without a deadline the same plugin's cycle is a normal no-path result.
  auto again = s->cycle();
  ASSERT_TRUE(again.ok()) << again.status.toString();
  EXPECT_EQ(again.result.decision().route(), v1::ROUTE_NO_PATH);
}

TEST(Server, RefusesToStartWithAPluginOfTheWrongAbiOrWithoutFactory) {
  for (const auto& [file, expected] : std::vector<std::pair<std::string, std::string>>{
           {"wrong_abi.yaml", "ABI"}, {"no_factory.yaml", "factory"}}) {
    SCOPED_TRACE(file);
    const auto check = run(binary("tseasl-server").string() + " --check-config " + testConfig(file).string() +
                           " --plugin-dir " + testPluginDir().string());
    EXPECT_EQ(check.exit_code, 2) << check.output;
    EXPECT_NE(check.output.find("search_spaces.broken.plugin"), std::string::npos) << check.output;
    EXPECT_NE(check.output.find(expected), std::string::npos) << check.output;
    const auto serve =
        run(binary("tseasl-server").string() + " --config " + testConfig(file).string() +
            " --listen 127.0.0.1:0 --metrics-listen off --plugin-dir " + testPluginDir().string());
    EXPECT_EQ(serve.exit_code, 2) << serve.output;
  }
}

TEST(Server, CheckConfigAcceptsTheDefaultAndNamesEveryError) {
  const auto ok = run(binary("tseasl-server").string() + " --check-config " + defaultConfig().string());
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  const auto dir = scratchDir("check-config");
  const auto bad = dir / "bad.yaml";
  std::ofstream(bad)
      << "server: {listen: \"127.0.0.1:1\", colour: blue}\n"
         "robots: {w: {max_speed: -1}}\n"
         "search_spaces: {k: {plugin: state_lattice, lattice_spacing: 0.7}, m: {plugin: missing}}\n"
         "arbiters: {a: {plugin: tseasl_alpha, alpha: 3}}\n"
         "profiles: {p: {search_space: k, arbiter: zz, robot: w}}\n";
  const auto out = run(binary("tseasl-server").string() + " --check-config " + bad.string());
  EXPECT_EQ(out.exit_code, 2);
  for (const char* needle :
       {"server.colour: unknown key", "robots.w: max_speed", "search_spaces.m.plugin", "missing",
        "arbiters.a: parameter 'alpha'", "profiles.p.arbiter: unknown id 'zz'"}) {
    EXPECT_NE(out.output.find(needle), std::string::npos) << needle << " in:\n" << out.output;
  }
  std::filesystem::remove_all(dir);
}

TEST(Server, HealthIsServing) {
  ServerProcess server(defaultConfig());
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  bool serving = false;
  ASSERT_TRUE(c.health(serving).ok());
  EXPECT_TRUE(serving);
}

TEST(Server, SigtermDrainsOpenStreamsAndExitsZero) {
  ServerProcess server(testConfig("faulty.yaml"), {"--log-level", "info"});
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  auto busy = c.navigate("busy", "slow");
  auto idle = c.navigate("idle", "default");
  sendWorld(*busy, smallForest(5), smallForestStart(), smallForestGoal());
  const auto seq = busy->requestCycle();
  std::this_thread::sleep_for(150ms);  // its 700 ms cycle is running
  auto exit_code = std::async(std::launch::async, [&server] { return server.terminate(); });
  // The running cycle finishes and is answered, then both streams end with UNAVAILABLE.
  auto result = busy->waitFor(seq, 10s);
  EXPECT_TRUE(result.ok()) << result.status.toString();
  for (auto* s : {busy.get(), idle.get()}) {
    const auto end = s->waitEnded(10s);
    ASSERT_TRUE(end.has_value());
    EXPECT_EQ(end->code, grpc::StatusCode::UNAVAILABLE) << end->toString();
    EXPECT_TRUE(end->message.starts_with("move:"))
        << "tells the client to resume elsewhere: " << end->message;
  }
  const auto code = exit_code.get();
  ASSERT_TRUE(code.has_value()) << "the server did not exit";
  EXPECT_EQ(*code, 0) << server.log();
  EXPECT_NE(server.log().find("draining"), std::string::npos);
}

}  // namespace
}  // namespace tseasl::test

namespace tseasl::test {
namespace {

TEST(Server, ACycleWhoseDeadlinePassesInTheQueueFailsWithoutPlanning) {
  ServerProcess server(testConfig("faulty.yaml"), {"--planning-threads", "1"});
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  auto first = c.navigate("first", "slow");    // holds the only planning thread for 700 ms
  auto second = c.navigate("second", "slow");  // waits behind it
  for (auto* s : {first.get(), second.get()})
    sendWorld(*s, smallForest(5), smallForestStart(), smallForestGoal());
  const auto a = first->requestCycle();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  client::CycleOptions o;
  o.deadline_ms = 200.0;
  const auto t0 = std::chrono::steady_clock::now();
  auto late = second->waitFor(second->requestCycle(o), std::chrono::seconds(10));
  const double waited =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(late.status.code, grpc::StatusCode::DEADLINE_EXCEEDED) << late.status.toString();
  EXPECT_NE(late.status.message.find("overloaded"), std::string::npos) << late.status.message;
  EXPECT_LT(waited, 1200.0) << "answered when the thread came free, not after a 700 ms plan of its own";
  EXPECT_TRUE(first->waitFor(a, std::chrono::seconds(10)).ok());
}

TEST(Server, ARunningSearchHandsItsThreadToAQueuedCycleOnceItHasASolution) {
  ServerProcess server(testConfig("yield.yaml"));
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  auto first = c.navigate("long", "default");
  auto second = c.navigate("short", "default");
  // A query across a 200 m forest: its first solution comes in a fraction of a second, its
  // optimum takes seconds.
  ForestOptions o;
  o.width_m = 200.0;
  o.height_m = 200.0;
  o.seed = 11;
  o.keep_clear = {{10.0, 100.0, 3.0}, {190.0, 100.0, 3.0}};
  sendWorld(*first, generateForest(o), {{10.0, 100.0, 0.0}, 0.0}, {190.0, 100.0, 0.0});
  sendWorld(*second, smallForest(5), smallForestStart(), smallForestGoal());
  client::CycleOptions long_cycle;
  long_cycle.deadline_ms = 15000.0;
  const auto a = first->requestCycle(long_cycle);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  // Queued behind it, needing the thread 200 ms after its request (9.8 s before its deadline).
  client::CycleOptions short_cycle;
  short_cycle.deadline_ms = 10000.0;
  const auto b = second->requestCycle(short_cycle);
  const auto ra = first->waitFor(a, std::chrono::seconds(30));
  const auto rb = second->waitFor(b, std::chrono::seconds(30));
  ASSERT_TRUE(ra.ok()) << ra.status.toString();
  ASSERT_TRUE(rb.ok()) << rb.status.toString();
  EXPECT_TRUE(ra.result.search().found());
  EXPECT_EQ(ra.result.search().stop_reason(), "yielded");
  // It ended before its optimum (0 on the wire: no iteration completed).
  EXPECT_NE(ra.result.search().final_eps(), 1.0);
  EXPECT_TRUE(rb.result.search().found());
  EXPECT_EQ(rb.result.search().stop_reason(), "none") << "nothing waited behind the second";
}

}  // namespace
}  // namespace tseasl::test
