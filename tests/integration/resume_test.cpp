// Sessions that survive their server: a robot whose server is killed, drains or restarts resumes
// on the same or another address with the trajectory it follows (Hello.resume), so the first
// cycle there arbitrates as if nothing had happened; and resume records are checked like any
// other input.

#include "integration_support.hpp"

#include "net.hpp"
#include "tseasl/api/convert.hpp"

#include <future>
#include <iostream>

namespace tseasl::test {
namespace {

using namespace std::chrono_literals;

client::SessionOptions resumingOptions() {
  client::SessionOptions o({true, true});
  o.auto_resume = true;
  return o;
}

/// Drives `cycles` cycles on the small forest, moving the robot a second along each selection;
/// the robot's state after the last one.
RobotState drive(client::Session& s, RobotState state, int cycles) {
  for (int k = 0; k < cycles; ++k) {
    auto out = s.cycleWith(nullptr, state);
    EXPECT_TRUE(out.ok()) << out.status.toString();
    if (!out.ok() || out.result.selected().points_size() < 2) return state;
    state = stateAfter(out.result.selected(), 1.0);
  }
  return state;
}

/// Two servers, a and b, and a resuming robot's session on a (the first of the client's list).
class TwoServers : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(a.running() && b.running()) << a.startError() << b.startError();
    ASSERT_TRUE(c.waitForConnected(10s));
    s = c.navigate("walker", "default", resumingOptions());
  }
  ServerProcess a{defaultConfig()};
  ServerProcess b{defaultConfig()};
  client::Client c{a.address() + "," + b.address()};
  std::unique_ptr<client::Session> s;
};

using Resume = TwoServers;

TEST_F(Resume, ARobotWhoseServerIsKilledResumesOnTheNextAddressKeepingItsTrajectory) {
  ASSERT_TRUE(s->helloAck().server_id().ends_with(":" + std::to_string(a.port())))
      << s->helloAck().server_id();
  EXPECT_FALSE(s->helloAck().resume_accepted());
  sendWorld(*s, smallForest(3), smallForestStart(), smallForestGoal());
  const RobotState state = drive(*s, smallForestStart(), 3);
  const auto record = s->resumeRecord();
  ASSERT_TRUE(record.has_value());
  EXPECT_EQ(record->last_cycle(), 3U);
  EXPECT_EQ(record->goal_id(), 1U);

  a.kill();
  const auto end = s->waitEnded(10s);
  ASSERT_TRUE(end.has_value());
  EXPECT_TRUE(client::isResumable(*end)) << end->toString();
  // The next cycle resumes by itself, on b, and arbitrates against what the robot follows.
  auto out = s->cycleWith(nullptr, state);
  ASSERT_TRUE(out.ok()) << out.status.toString();
  EXPECT_EQ(s->resumes(), 1U);
  EXPECT_TRUE(s->helloAck().server_id().ends_with(":" + std::to_string(b.port())));
  EXPECT_TRUE(s->helloAck().resume_accepted());
  EXPECT_TRUE(out.result.resumed());
  EXPECT_EQ(out.result.cycle(), 4U) << "the cycle numbers go on";
  EXPECT_EQ(out.result.decision().route(), v1::ROUTE_PREVIOUS_KEPT)
      << api::routeName(out.result.decision().route());
  EXPECT_TRUE(out.result.decision().mhd_defined());
  EXPECT_EQ(out.result.decision().mhd(), 0.0);
  // Only the first cycle resumes.
  auto next = s->cycleWith(nullptr, stateAfter(out.result.selected(), 1.0));
  ASSERT_TRUE(next.ok()) << next.status.toString();
  EXPECT_FALSE(next.result.resumed());
  EXPECT_NE(next.result.decision().route(), v1::ROUTE_FIRST_CYCLE);
}

TEST_F(Resume, AResumedTrajectoryThatNowCollidesIsRepairedNotForgotten) {
  const CostMap map = smallForest(3);
  sendWorld(*s, map, smallForestStart(), smallForestGoal());
  const RobotState state = drive(*s, smallForestStart(), 2);
  const auto record = s->resumeRecord();
  ASSERT_TRUE(record.has_value());
  a.kill();
  ASSERT_TRUE(s->waitEnded(10s).has_value());
  // While it was away, the robot saw a tree on its trajectory, 4 m ahead: the map it resends has it.
  const Trajectory followed = api::fromMessage(record->trajectory());
  const auto ahead = followed.interpolateAtArcLength(followed.project(state.pose).s + 4.0);
  const CellIndex cell = map.worldToCell(ahead.x, ahead.y);
  MapPatch tree{cell.i - 2, cell.j - 2, 5, 5, std::vector<std::uint8_t>(25, cost::kLethal), {}};
  EXPECT_FALSE(s->sendPatch(tree).ok()) << "the stream has ended";
  auto out = s->cycleWith(nullptr, state);
  ASSERT_TRUE(out.ok()) << out.status.toString();
  EXPECT_TRUE(out.result.resumed());
  const auto& d = out.result.decision();
  EXPECT_TRUE(d.prev_evaluated());
  EXPECT_TRUE(d.prev_collided()) << "the resumed trajectory runs into the new tree";
  EXPECT_NE(d.route(), v1::ROUTE_FIRST_CYCLE);
  EXPECT_GE(d.cost_prev_repaired(), 0.0) << "it was repaired: " << api::routeName(d.route());
}

TEST_F(Resume, ADrainingServerSendsItsRobotsToAnotherReplicaWithoutLosingACycle) {
  sendWorld(*s, smallForest(4), smallForestStart(), smallForestGoal());
  const RobotState state = drive(*s, smallForestStart(), 2);
  auto exit_code = std::async(std::launch::async, [this] { return a.terminate(); });
  const auto end = s->waitEnded(10s);
  ASSERT_TRUE(end.has_value());
  EXPECT_EQ(end->code, grpc::StatusCode::UNAVAILABLE);
  EXPECT_TRUE(end->message.starts_with("move:")) << end->message;
  const auto t0 = std::chrono::steady_clock::now();
  auto out = s->cycleWith(nullptr, state);
  const double resume_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(out.ok()) << out.status.toString();
  std::cout << "resumed on the other replica and planned in " << resume_ms << " ms\n";
  EXPECT_TRUE(out.result.resumed());
  EXPECT_EQ(out.result.decision().route(), v1::ROUTE_PREVIOUS_KEPT);
  EXPECT_EQ(out.result.decision().mhd(), 0.0);
  EXPECT_EQ(exit_code.get(), 0);
}

TEST_F(Resume, CyclesSentBackToBackWhileTheServerDrainsAllGetAnAnswer) {
  // The drain ends the stream right after the running cycle's answer, while the client may
  // already write the next request: that write fails a few milliseconds before the client's
  // reader has the stream's status. The cycle must resume then, not fail and leave the robot a
  // period without an answer. (A race: without the wait for the status this failed about one
  // run in five here.)
  sendWorld(*s, smallForest(5), smallForestStart(), smallForestGoal());
  const RobotState state = drive(*s, smallForestStart(), 1);
  auto exit_code = std::async(std::launch::async, [this] { return a.terminate(); });
  for (int cycle = 1; s->resumes() == 0 && cycle <= 400; ++cycle) {
    auto out = s->cycleWith(nullptr, state);
    ASSERT_TRUE(out.ok()) << "cycle " << cycle << ": " << out.status.toString();
  }
  EXPECT_EQ(s->resumes(), 1U) << "the session moved to b";
  EXPECT_EQ(exit_code.get(), 0);
}

TEST(ResumeOnePort, AClientReconnectsWithinItsBackoffOnceItsServerIsBack) {
  const int port = freePort();
  const std::vector<std::string> same_port = {"--listen", "127.0.0.1:" + std::to_string(port)};
  auto server = std::make_unique<ServerProcess>(defaultConfig(), same_port);
  ASSERT_TRUE(server->running()) << server->startError();
  client::Client c(server->address());
  auto s = c.navigate("walker", "default", resumingOptions());
  sendWorld(*s, smallForest(5), smallForestStart(), smallForestGoal());
  const RobotState state = drive(*s, smallForestStart(), 2);
  server->kill();
  ASSERT_TRUE(s->waitEnded(10s).has_value());
  // Down long enough for the channel's own reconnect backoff to reach its maximum (2 s).
  std::this_thread::sleep_for(5s);
  server = std::make_unique<ServerProcess>(defaultConfig(), same_port);
  ASSERT_TRUE(server->running()) << server->startError();
  const auto back = std::chrono::steady_clock::now();  // it serves from here on
  auto out = s->cycleWith(nullptr, state);
  const double gap_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - back).count();
  ASSERT_TRUE(out.ok()) << out.status.toString();
  std::cout << "a result again " << gap_s << " s after the server was back\n";
  RecordProperty("gap_s", std::to_string(gap_s));
  EXPECT_TRUE(out.result.resumed());
  // The channel's backoff is at most 2 s (+20 % jitter); a hello that gave up on a cached failure
  // (as before the wait-for-ready hello) took 13.8 s.
  EXPECT_LT(gap_s, 4.0);
}

/// A raw Navigate stream, for resume records the SDK would never send.
struct RawStream {
  explicit RawStream(const std::string& address)
      : channel(grpc::CreateChannel(address, grpc::InsecureChannelCredentials())),
        stub(v1::Planner::NewStub(channel)),
        stream(stub->Navigate(&context)) {}
  v1::ServerMessage read() {
    v1::ServerMessage m;
    EXPECT_TRUE(stream->Read(&m));
    return m;
  }
  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<v1::Planner::Stub> stub;
  grpc::ClientContext context;
  std::unique_ptr<grpc::ClientReaderWriter<v1::ClientMessage, v1::ServerMessage>> stream;
};

v1::ResumeRecord straightRecord(std::uint64_t goal_id) {
  v1::ResumeRecord r;
  for (int k = 0; k <= 20; ++k) {
    auto* p = r.mutable_trajectory()->add_points();
    p->set_x(4.0 + k);
    p->set_y(20.0);
    p->set_s(k);
    p->set_t(k);
    p->set_v(1.0);
  }
  r.set_goal_id(goal_id);
  r.set_last_cycle(41);
  return r;
}

/// Opens a session with `record` and drives one cycle on the small forest; the errors before the
/// cycle's result, and the result.
std::pair<std::vector<v1::Error>, v1::CycleResult> helloThenCycle(const std::string& address,
                                                                  const v1::ResumeRecord& record,
                                                                  bool expect_accepted) {
  RawStream raw(address);
  v1::ClientMessage m;
  m.set_sequence(1);
  m.mutable_hello()->set_robot_id("raw");
  *m.mutable_hello()->mutable_resume() = record;
  EXPECT_TRUE(raw.stream->Write(m));
  const auto ack = raw.read();
  EXPECT_TRUE(ack.has_hello_ack());
  EXPECT_EQ(ack.hello_ack().resume_accepted(), expect_accepted);
  std::uint64_t seq = 1;
  const auto send = [&](auto fill) {
    v1::ClientMessage x;
    x.set_sequence(++seq);
    fill(x);
    EXPECT_TRUE(raw.stream->Write(x));
  };
  send([](v1::ClientMessage& x) { api::toMessage(smallForest(3), *x.mutable_map()); });
  send([](v1::ClientMessage& x) { api::toMessage(smallForestStart(), *x.mutable_state()); });
  send([](v1::ClientMessage& x) {
    api::toMessage(smallForestGoal(), *x.mutable_goal()->mutable_pose());
    x.mutable_goal()->set_goal_id(7);
  });
  send([](v1::ClientMessage& x) { x.mutable_cycle(); });
  std::vector<v1::Error> errors;
  for (;;) {
    auto r = raw.read();
    if (r.has_error()) {
      EXPECT_EQ(r.sequence(), 1U) << "errors about the resume record name the hello";
      errors.push_back(r.error());
      continue;
    }
    EXPECT_TRUE(r.has_cycle());
    raw.stream->WritesDone();
    return {errors, r.cycle()};
  }
}

TEST(ResumeRecord, AMalformedResumeRecordIsNamedAndTheSessionGoesOnWithoutIt) {
  ServerProcess server(defaultConfig());
  ASSERT_TRUE(server.running()) << server.startError();
  struct Case {
    const char* what;
    std::function<void(v1::ResumeRecord&)> spoil;
    const char* field;
  };
  const std::vector<Case> cases = {
      {"a NaN", [](v1::ResumeRecord& r) { r.mutable_trajectory()->mutable_points(3)->set_x(std::nan("")); },
       "hello.resume.trajectory.points[3].x"},
      {"one point",
       [](v1::ResumeRecord& r) { r.mutable_trajectory()->mutable_points()->DeleteSubrange(1, 20); },
       "hello.resume.trajectory.points"},
      {"time running back",
       [](v1::ResumeRecord& r) { r.mutable_trajectory()->mutable_points(5)->set_t(0.5); },
       "hello.resume.trajectory.points[5]"},
      {"a jump", [](v1::ResumeRecord& r) { r.mutable_trajectory()->mutable_points(9)->set_y(1e6); },
       "hello.resume.trajectory.points[9]"},
      {"an arc length that runs away (it was resampled into 1e78 samples)",
       [](v1::ResumeRecord& r) {
         for (auto& p : *r.mutable_trajectory()->mutable_points()) p.set_s(p.s() * 1e77);
       },
       "hello.resume.trajectory.points[1]"},
      {"an absurd speed", [](v1::ResumeRecord& r) { r.mutable_trajectory()->mutable_points(2)->set_v(1e30); },
       "hello.resume.trajectory.points[2].v"},
      {"a cycle number at the end of the counter", [](v1::ResumeRecord& r) { r.set_last_cycle(~0ULL); },
       "hello.resume.last_cycle"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    v1::ResumeRecord r = straightRecord(7);
    c.spoil(r);
    const auto [errors, result] = helloThenCycle(server.address(), r, false);
    ASSERT_EQ(errors.size(), 1U);
    EXPECT_EQ(errors[0].code(), static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));
    EXPECT_EQ(errors[0].field(), c.field) << errors[0].message();
    EXPECT_FALSE(result.resumed());
    EXPECT_EQ(result.decision().route(), v1::ROUTE_FIRST_CYCLE);
    EXPECT_EQ(result.cycle(), 1U);
  }
  {
    SCOPED_TRACE("a well-formed record for another goal");
    const auto [errors, result] = helloThenCycle(server.address(), straightRecord(8), true);
    ASSERT_EQ(errors.size(), 1U);
    EXPECT_EQ(errors[0].field(), "hello.resume.goal_id") << errors[0].message();
    EXPECT_EQ(result.decision().route(), v1::ROUTE_FIRST_CYCLE);
    EXPECT_EQ(result.cycle(), 42U) << "the numbers still go on";
  }
  {
    SCOPED_TRACE("a record off the map");
    v1::ResumeRecord r = straightRecord(7);
    for (auto& p : *r.mutable_trajectory()->mutable_points()) p.set_y(p.y() + 100.0);
    const auto [errors, result] = helloThenCycle(server.address(), r, true);
    ASSERT_EQ(errors.size(), 1U);
    EXPECT_EQ(errors[0].field(), "hello.resume.trajectory.points[0]") << errors[0].message();
    EXPECT_EQ(result.decision().route(), v1::ROUTE_FIRST_CYCLE);
  }
  {
    SCOPED_TRACE("a good record");
    const auto [errors, result] = helloThenCycle(server.address(), straightRecord(7), true);
    EXPECT_TRUE(errors.empty());
    EXPECT_TRUE(result.resumed());
    EXPECT_NE(result.decision().route(), v1::ROUTE_FIRST_CYCLE);
    EXPECT_TRUE(result.decision().prev_evaluated());
  }
}

}  // namespace
}  // namespace tseasl::test
