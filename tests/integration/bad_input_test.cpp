// Bad input over a real stream: each gets its status code and a message naming the field, the
// session goes on, and another robot's session is not disturbed.

#include "integration_support.hpp"

#include <cmath>
#include <limits>

namespace tseasl::test {
namespace {

using namespace std::chrono_literals;

struct BadMessage {
  std::string name;
  v1::ClientMessage message;
  grpc::StatusCode code;
  std::string field;
};

v1::ClientMessage mapMessage(std::uint32_t w, std::uint32_t h, double resolution, std::size_t cells) {
  v1::ClientMessage m;
  auto* info = m.mutable_map()->mutable_info();
  info->set_resolution(resolution);
  info->set_width(w);
  info->set_height(h);
  m.mutable_map()->set_cells(std::string(cells, '\0'));
  return m;
}

v1::ClientMessage stateMessage(double x, double y, double yaw, double speed) {
  v1::ClientMessage m;
  m.mutable_state()->mutable_pose()->set_x(x);
  m.mutable_state()->mutable_pose()->set_y(y);
  m.mutable_state()->mutable_pose()->set_yaw(yaw);
  m.mutable_state()->set_speed(speed);
  return m;
}

std::vector<BadMessage> badMessages() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<BadMessage> cases;
  cases.push_back(
      {"wrong cell count", mapMessage(200, 200, 0.2, 1000), grpc::StatusCode::INVALID_ARGUMENT, "map.cells"});
  cases.push_back({"zero resolution", mapMessage(10, 10, 0.0, 100), grpc::StatusCode::INVALID_ARGUMENT,
                   "map.info.resolution"});
  cases.push_back({"negative resolution", mapMessage(10, 10, -0.2, 100), grpc::StatusCode::INVALID_ARGUMENT,
                   "map.info.resolution"});
  cases.push_back({"NaN resolution", mapMessage(10, 10, nan, 100), grpc::StatusCode::INVALID_ARGUMENT,
                   "map.info.resolution"});
  cases.push_back(
      {"zero width", mapMessage(0, 10, 0.2, 0), grpc::StatusCode::INVALID_ARGUMENT, "map.info.width"});
  cases.push_back({"absurd height", mapMessage(10, 4000000000U, 0.2, 0), grpc::StatusCode::INVALID_ARGUMENT,
                   "map.info.height"});
  cases.push_back({"over max_map_cells", mapMessage(3000, 3000, 0.2, 0), grpc::StatusCode::RESOURCE_EXHAUSTED,
                   "map.info"});
  {
    auto m = mapMessage(10, 10, 0.2, 100);
    m.mutable_map()->mutable_info()->set_origin_x(std::numeric_limits<double>::infinity());
    cases.push_back({"infinite origin", m, grpc::StatusCode::INVALID_ARGUMENT, "map.info.origin_x"});
  }
  {
    auto m = mapMessage(10, 10, 0.2, 100);
    m.mutable_map()->mutable_info()->set_origin_y(1e300);
    cases.push_back({"origin beyond any cell index", m, grpc::StatusCode::INVALID_ARGUMENT, "map.info"});
  }
  {
    auto m = mapMessage(10, 10, 0.2, 100);
    for (int k = 0; k < 99; ++k) m.mutable_map()->add_elevation(1.0F);
    cases.push_back({"elevation of the wrong size", m, grpc::StatusCode::INVALID_ARGUMENT, "map.elevation"});
  }
  {
    auto m = mapMessage(10, 10, 0.2, 100);
    for (int k = 0; k < 100; ++k) m.mutable_map()->add_elevation(k == 42 ? 1e6F : 300.0F);
    cases.push_back({"elevation out of range", m, grpc::StatusCode::INVALID_ARGUMENT, "map.elevation"});
  }
  {
    auto m = mapMessage(10, 10, 0.2, 100);
    for (int k = 0; k < 100; ++k)
      m.mutable_map()->add_elevation(k == 7 ? std::numeric_limits<float>::infinity() : 300.0F);
    cases.push_back({"infinite elevation", m, grpc::StatusCode::INVALID_ARGUMENT, "map.elevation"});
  }
  {
    v1::ClientMessage m;
    m.mutable_patch()->set_width(5);
    m.mutable_patch()->set_height(5);
    m.mutable_patch()->set_cells(std::string(25, '\0'));
    for (int k = 0; k < 24; ++k) m.mutable_patch()->add_elevation(2.0F);
    cases.push_back(
        {"patch elevation of the wrong size", m, grpc::StatusCode::INVALID_ARGUMENT, "patch.elevation"});
  }
  cases.push_back(
      {"NaN state", stateMessage(nan, 1, 0, 0), grpc::StatusCode::INVALID_ARGUMENT, "state.pose.x"});
  cases.push_back({"infinite speed", stateMessage(1, 1, 0, -std::numeric_limits<double>::infinity()),
                   grpc::StatusCode::INVALID_ARGUMENT, "state.speed"});
  // Found by the client_message fuzzer: a speed of 1e48 m/s made KEASL's braking edge overflow.
  cases.push_back(
      {"absurd speed", stateMessage(1, 1, 0, 1e48), grpc::StatusCode::INVALID_ARGUMENT, "state.speed"});
  {
    v1::ClientMessage m;
    m.mutable_state()->set_speed(1.0);
    cases.push_back({"state without pose", m, grpc::StatusCode::INVALID_ARGUMENT, "state.pose"});
  }
  {
    v1::ClientMessage m;
    m.mutable_goal()->mutable_pose()->set_yaw(nan);
    cases.push_back({"NaN goal", m, grpc::StatusCode::INVALID_ARGUMENT, "goal.pose.yaw"});
  }
  {
    v1::ClientMessage m;
    m.mutable_patch()->set_x(190);
    m.mutable_patch()->set_width(20);
    m.mutable_patch()->set_height(2);
    m.mutable_patch()->set_cells(std::string(40, '\0'));
    cases.push_back({"patch off the map", m, grpc::StatusCode::INVALID_ARGUMENT, "patch.width"});
  }
  {
    v1::ClientMessage m;
    m.mutable_patch()->set_width(5);
    m.mutable_patch()->set_height(5);
    m.mutable_patch()->set_cells(std::string(24, '\0'));
    cases.push_back({"patch with a wrong cell count", m, grpc::StatusCode::INVALID_ARGUMENT, "patch.cells"});
  }
  {
    v1::ClientMessage m;
    m.mutable_hello()->set_robot_id("again");
    cases.push_back({"second hello", m, grpc::StatusCode::FAILED_PRECONDITION, "hello"});
  }
  {
    // What a cycle request carries is checked as the separate messages are, and the cycle does
    // not run.
    v1::ClientMessage m;
    *m.mutable_cycle()->mutable_state() = stateMessage(nan, 1, 0, 0).state();
    cases.push_back({"cycle with a NaN state", m, grpc::StatusCode::INVALID_ARGUMENT, "cycle.state.pose.x"});
  }
  {
    v1::ClientMessage m;
    m.mutable_cycle()->mutable_patch()->set_x(190);
    m.mutable_cycle()->mutable_patch()->set_width(20);
    m.mutable_cycle()->mutable_patch()->set_height(2);
    m.mutable_cycle()->mutable_patch()->set_cells(std::string(40, '\0'));
    *m.mutable_cycle()->mutable_state() = stateMessage(4, 4, 0, 0).state();
    cases.push_back(
        {"cycle with a patch off the map", m, grpc::StatusCode::INVALID_ARGUMENT, "cycle.patch.width"});
  }
  cases.push_back({"empty message", v1::ClientMessage{}, grpc::StatusCode::INVALID_ARGUMENT, "payload"});
  return cases;
}

/// The next error answered about `sequence`.
std::optional<v1::Error> errorAbout(client::Session& s, std::uint64_t sequence) {
  while (auto m = s.next(10s)) {
    if (m->has_error() && m->sequence() == sequence) return m->error();
  }
  return std::nullopt;
}

TEST(BadInput, EachMalformedMessageGetsItsStatusAndTheSessionGoesOn) {
  ServerProcess server(defaultConfig());
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  auto bystander = c.navigate("bystander", "default");
  sendWorld(*bystander, smallForest(4), smallForestStart(), smallForestGoal());
  auto before = bystander->cycle();
  ASSERT_TRUE(before.ok());

  auto s = c.navigate("clumsy", "default");
  const CostMap map = smallForest(4);
  ASSERT_TRUE(s->sendMap(map).ok());  // 200 x 200 cells
  for (auto& bad : badMessages()) {
    SCOPED_TRACE(bad.name);
    const auto seq = s->sendRaw(bad.message);
    ASSERT_NE(seq, 0u);
    const auto err = errorAbout(*s, seq);
    ASSERT_TRUE(err.has_value());
    EXPECT_EQ(err->code(), static_cast<int>(bad.code)) << err->message();
    EXPECT_EQ(err->field().rfind(bad.field, 0), 0u) << err->field() << ": " << err->message();
    EXPECT_FALSE(err->message().empty());
  }
  // None of it changed the session: a valid cycle on the map sent first works.
  ASSERT_TRUE(s->sendState(smallForestStart()).ok());
  ASSERT_TRUE(s->sendGoal(smallForestGoal()).ok());
  auto ok = s->cycle();
  ASSERT_TRUE(ok.ok()) << ok.status.toString();
  EXPECT_EQ(ok.result.map_version(), 1u);
  EXPECT_GT(ok.result.selected().points_size(), 2);
  // The other robot saw nothing of it.
  auto after = bystander->cycle();
  ASSERT_TRUE(after.ok());
  EXPECT_FALSE(bystander->ended().has_value());
}

TEST(BadInput, TheSdkReportsErrorsAboutEarlierMessagesWithTheCycleThatFollows) {
  ServerProcess server(defaultConfig());
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  auto s = c.navigate("forgetful", "default");
  sendWorld(*s, smallForest(4), smallForestStart(), smallForestGoal());
  // A patch that does not fit the map, then a cycle: the cycle runs on the old map, and its
  // outcome says that the patch was refused.
  v1::ClientMessage bad;
  bad.mutable_patch()->set_x(190);
  bad.mutable_patch()->set_width(20);
  bad.mutable_patch()->set_height(2);
  bad.mutable_patch()->set_cells(std::string(40, '\0'));
  const auto seq = s->sendRaw(bad);
  ASSERT_NE(seq, 0U);
  const auto outcome = s->cycle();
  ASSERT_TRUE(outcome.ok()) << outcome.status.toString();
  ASSERT_EQ(outcome.message_errors.size(), 1U);
  EXPECT_EQ(outcome.message_errors[0].sequence, seq);
  EXPECT_EQ(outcome.message_errors[0].status.code, grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(outcome.message_errors[0].status.field.rfind("patch", 0), 0U)
      << outcome.message_errors[0].status.field;
  // Reported once: the next cycle has none.
  const auto next = s->cycle();
  ASSERT_TRUE(next.ok());
  EXPECT_TRUE(next.message_errors.empty());
}

TEST(BadInput, CyclesBeforeMapStateAndGoalOrWithPosesOffTheMap) {
  ServerProcess server(defaultConfig());
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  auto s = c.navigate("eager", "default");
  auto expect = [&](grpc::StatusCode code, const std::string& field, const std::string& words) {
    auto out = s->cycle();
    EXPECT_EQ(out.status.code, code) << out.status.toString();
    EXPECT_EQ(out.status.field, field);
    EXPECT_NE(out.status.message.find(words), std::string::npos) << out.status.message;
  };
  expect(grpc::StatusCode::FAILED_PRECONDITION, "cycle", "map");
  const CostMap map = smallForest(2);
  ASSERT_TRUE(s->sendMap(map).ok());
  expect(grpc::StatusCode::FAILED_PRECONDITION, "cycle", "state");
  ASSERT_TRUE(s->sendState({{-5.0, 20.0, 0.0}, 0.0}).ok());
  expect(grpc::StatusCode::FAILED_PRECONDITION, "cycle", "goal");
  ASSERT_TRUE(s->sendGoal({36.0, 20.0, 0.0}).ok());
  expect(grpc::StatusCode::INVALID_ARGUMENT, "state.pose", "off the map");
  ASSERT_TRUE(s->sendState(smallForestStart()).ok());
  ASSERT_TRUE(s->sendGoal({36.0, 80.0, 0.0}).ok());
  expect(grpc::StatusCode::INVALID_ARGUMENT, "goal.pose", "off the map");
  ASSERT_TRUE(s->sendGoal(smallForestGoal()).ok());
  auto ok = s->cycle();
  EXPECT_TRUE(ok.ok()) << ok.status.toString();
  client::CycleOptions bad_deadline;
  bad_deadline.deadline_ms = -1.0;
  auto out = s->cycle(bad_deadline);
  EXPECT_EQ(out.status.code, grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(out.status.field, "cycle.deadline_ms");
  // Found by the client_message fuzzer: a huge budget overflowed the clock it was added to.
  bad_deadline.deadline_ms = 1.9e59;
  out = s->cycle(bad_deadline);
  EXPECT_EQ(out.status.code, grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(out.status.field, "cycle.deadline_ms");
  EXPECT_NE(out.status.message.find("at most"), std::string::npos) << out.status.message;
  EXPECT_TRUE(s->cycle().ok()) << "the session goes on";
}

TEST(BadInput, SessionsThatCannotStartEndWithAStatus) {
  ServerProcess server(testConfig("limits.yaml"));
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  std::unique_ptr<client::Session> s;
  auto unknown = c.tryNavigate("r1", "no_such_profile", s);
  EXPECT_EQ(unknown.code, grpc::StatusCode::NOT_FOUND);
  EXPECT_NE(unknown.message.find("no_such_profile"), std::string::npos) << unknown.message;
  EXPECT_NE(unknown.message.find("known: default"), std::string::npos) << unknown.message;
  auto bad_id = c.tryNavigate("has space", "default", s);
  EXPECT_EQ(bad_id.code, grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(bad_id.message.find("hello.robot_id"), std::string::npos) << bad_id.message;

  std::vector<std::unique_ptr<client::Session>> open;
  for (int i = 0; i < 3; ++i) open.push_back(c.navigate("r" + std::to_string(i)));
  auto fourth = c.tryNavigate("r9", "default", s);
  EXPECT_EQ(fourth.code, grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(fourth.message.find("max_sessions"), std::string::npos) << fourth.message;
  // Replacing one of the three is not a fourth session.
  auto again = c.tryNavigate("r1", "default", s);
  EXPECT_TRUE(again.ok()) << again.toString();

  // A message over max_message_bytes ends that stream with RESOURCE_EXHAUSTED (gRPC's limit).
  CostMap big(GridInfo{0.2, 290, 290, 0.0, 0.0, "map"});  // 84 kB, fits max_map_cells
  ASSERT_TRUE(open[0]->sendMap(big).ok());
  CostMap huge(GridInfo{0.2, 600, 600, 0.0, 0.0, "map"});  // 360 kB > 200 kB
  // The write itself may succeed (the server refuses it after reading); the stream's end says.
  (void)open[2]->sendMap(huge);
  const auto end = open[2]->waitEnded(10s);
  ASSERT_TRUE(end.has_value());
  EXPECT_EQ(end->code, grpc::StatusCode::RESOURCE_EXHAUSTED) << end->toString();
  // The others go on.
  ASSERT_TRUE(open[0]->sendState({{5.0, 5.0, 0.0}, 0.0}).ok());
  ASSERT_TRUE(open[0]->sendGoal({50.0, 50.0, 0.0}).ok());
  auto cycle = open[0]->cycle();
  EXPECT_TRUE(cycle.ok()) << cycle.status.toString();
}

TEST(BadInput, AFirstMessageThatIsNotAHelloEndsTheStream) {
  ServerProcess server(defaultConfig());
  ASSERT_TRUE(server.running()) << server.startError();
  auto channel = grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials());
  auto stub = v1::Planner::NewStub(channel);
  grpc::ClientContext ctx;
  auto stream = stub->Navigate(&ctx);
  v1::ClientMessage m = stateMessage(1, 1, 0, 0);
  stream->Write(m);
  v1::ServerMessage reply;
  EXPECT_FALSE(stream->Read(&reply));
  const auto st = stream->Finish();
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("hello"), std::string::npos) << st.error_message();
}

TEST(BadInput, UnaryPlanNamesTheFieldAtFault) {
  ServerProcess server(defaultConfig());
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  v1::PlanRequest req;
  v1::PlanResponse res;
  auto st = c.plan(req, res);
  EXPECT_EQ(st.code, grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.message.find("map"), std::string::npos);
  api::toMessage(smallForest(1), *req.mutable_map());
  api::toMessage(RobotState{{100.0, 1.0, 0.0}, 0.0}, *req.mutable_start());
  api::toMessage(smallForestGoal(), *req.mutable_goal());
  st = c.plan(req, res);
  EXPECT_EQ(st.code, grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.message.find("start.pose"), std::string::npos) << st.message;
  api::toMessage(smallForestStart(), *req.mutable_start());
  req.set_deadline_ms(1e300);
  st = c.plan(req, res);
  EXPECT_EQ(st.code, grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.message.find("deadline_ms: must be at most"), std::string::npos) << st.message;
  req.set_profile("nope");
  st = c.plan(req, res);
  EXPECT_EQ(st.code, grpc::StatusCode::NOT_FOUND);
}

}  // namespace
}  // namespace tseasl::test
