// Clients that misbehave against a real server, each on loopback and bounded in time, while a
// well-behaved robot keeps planning.
#include "attacks.hpp"
#include "integration_support.hpp"
#include "net.hpp"

#include "tseasl/api/convert.hpp"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <regex>
#include <string>

namespace tseasl::test {
namespace {

using namespace std::chrono_literals;

TEST(Abuse, AClientThatWritesButNeverReadsStopsBeingServedAndOthersPlanOn) {
  const int metrics_port = freePort();
  ServerProcess server(defaultConfig(), {"--metrics-listen", "127.0.0.1:" + std::to_string(metrics_port)});
  ASSERT_TRUE(server.running()) << server.startError();
  // The greedy client, on its own connection: a world, then cycle requests asking for the search
  // sets (large answers) as fast as it can write them, never reading an answer.
  auto channel = grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials());
  auto stub = v1::Planner::NewStub(channel);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + 20s);
  auto stream = stub->Navigate(&ctx);
  std::atomic<int> written{0};
  std::atomic<bool> stop{false};
  auto writer = std::async(std::launch::async, [&] {
    std::vector<v1::ClientMessage> world(4);
    world[0].mutable_hello()->set_robot_id("greedy");
    api::toMessage(smallForest(6), *world[1].mutable_map());
    api::toMessage(smallForestStart(), *world[2].mutable_state());
    api::toMessage(smallForestGoal(), *world[3].mutable_goal()->mutable_pose());
    for (const auto& m : world) {
      if (!stream->Write(m)) return;
    }
    for (std::uint64_t k = 1; !stop; ++k) {
      v1::ClientMessage m;
      m.set_sequence(k);
      m.mutable_cycle()->set_record_search_sets(true);
      if (!stream->Write(m)) return;  // blocks in flow control once the server stops reading
      ++written;
      std::this_thread::sleep_for(5ms);
    }
  });
  // Its answers fill the transport's windows, then 8 wait in the server, and the server stops
  // reading: no more of its cycles run, however long it writes.
  std::this_thread::sleep_for(5s);
  const double early = metric(fetchMetrics(metrics_port), "tseasl_cycles_total");
  std::this_thread::sleep_for(2500ms);
  const double later = metric(fetchMetrics(metrics_port), "tseasl_cycles_total");
  EXPECT_GT(early, 2.0) << "it was served at first";
  EXPECT_LE(later - early, 1.0) << "its cycles stopped: " << early << " then " << later << ", "
                                << written.load() << " requests written";
  // A well-behaved robot plans meanwhile.
  client::Client c(server.address());
  auto robot = c.navigate("steady", "default");
  sendWorld(*robot, smallForest(5), smallForestStart(), smallForestGoal());
  for (int k = 0; k < 3; ++k) {
    const auto r = robot->waitFor(robot->requestCycle(), 30s);
    EXPECT_TRUE(r.ok()) << r.status.toString();
  }
  stop = true;
  ctx.TryCancel();
  writer.get();
  EXPECT_TRUE(server.running());
}

/// A server with TLS and identities, a good robot ("steady") planning cycle after cycle, and an
/// attack running beside it until the robot has planned `cycles` times. Every one of the robot's
/// cycles must succeed, and the server must be up at the end.
class UnderAttack : public ::testing::Test {
 protected:
  UnderAttack()
      : files_("abuse", {"steady", "greedy", "churner", "flooder", "opener", "thief"}),
        server_(files_.config, {"--metrics-listen", "127.0.0.1:" + std::to_string(metrics_port_)}) {}

  template <class Attack>
  void run(Attack attack, int cycles = 8) {
    ASSERT_TRUE(server_.running()) << server_.startError();
    std::atomic<bool> stop{false};
    std::thread attacker([&] { attack(server_.address(), stop); });
    client::Client c(server_.address(), files_.as("steady"));
    std::unique_ptr<client::Session> robot;
    const auto st = c.tryNavigate("steady", "default", robot, {}, 10s);
    ASSERT_TRUE(st.ok()) << st.toString();
    sendWorld(*robot, smallForest(5), smallForestStart(), smallForestGoal());
    int planned = 0;
    for (int k = 0; k < cycles; ++k) {
      const auto r = robot->cycle({}, 30s);
      EXPECT_TRUE(r.ok()) << "cycle " << k << ": " << r.status.toString();
      planned += r.ok() ? 1 : 0;
    }
    stop = true;
    attacker.join();
    EXPECT_EQ(planned, cycles);
    EXPECT_FALSE(robot->ended().has_value()) << "the good robot's stream was not disturbed";
    bool serving = false;
    EXPECT_TRUE(c.health(serving).ok());
    EXPECT_TRUE(serving);
  }
  SecureFiles files_;
  int metrics_port_ = freePort();
  ServerProcess server_;
  Outcomes out_;
};

TEST_F(UnderAttack, TwoThousandStreamsOpenedAndClosed) {
  run(
      [&](const std::string& a, const std::atomic<bool>& stop) {
        openAndCloseStreams(a, files_.as("opener"), "opener", 2000, stop, out_);
      },
      4);
  // The robot's few cycles may end before all 2,000: the attack runs on to the count alone.
  std::atomic<bool> never{false};
  const int before = out_.total();
  openAndCloseStreams(server_.address(), files_.as("opener"), "opener", 2000 - before, never, out_);
  EXPECT_EQ(out_.count("OK"), out_.total()) << out_.summary();
  EXPECT_GE(out_.total(), 2000);
  double sessions = -1.0;
  for (int k = 0; k < 50 && (sessions = metric(fetchMetrics(metrics_port_), "tseasl_sessions")) != 0.0; ++k)
    std::this_thread::sleep_for(100ms);
  EXPECT_EQ(sessions, 0.0) << "every stream was released";
}

TEST_F(UnderAttack, AClientThatNeverReads) {
  run([&](const std::string& a, const std::atomic<bool>& stop) {
    neverRead(a, files_.as("greedy"), "greedy", stop, out_);
  });
}

TEST_F(UnderAttack, AClientChurningResolutions) {
  run([&](const std::string& a, const std::atomic<bool>& stop) {
    churnResolutions(a, files_.as("churner"), "churner", stop, out_);
  });
  EXPECT_GT(out_.total(), 0);
  EXPECT_EQ(out_.count("INTERNAL"), 0) << out_.summary();
}

TEST_F(UnderAttack, OversizedAndMalformedMessages) {
  run([&](const std::string& a, const std::atomic<bool>& stop) {
    malformed(a, files_.as("flooder"), "flooder", stop, out_);
  });
  EXPECT_GT(out_.count("RESOURCE_EXHAUSTED"), 0) << out_.summary();
  EXPECT_GT(out_.count("INVALID_ARGUMENT"), 0) << out_.summary();
  EXPECT_EQ(out_.count("INTERNAL"), 0) << out_.summary();
}

TEST_F(UnderAttack, ClientsWithoutCredentials) {
  run([&](const std::string& a, const std::atomic<bool>& stop) {
    noCredentials(a, files_.as(""), stop, out_);
  });
  EXPECT_GT(out_.total(), 0);
  EXPECT_EQ(out_.count("UNAUTHENTICATED"), out_.total()) << out_.summary();
}

TEST_F(UnderAttack, ARobotTakingAnotherRobotsId) {
  run([&](const std::string& a, const std::atomic<bool>& stop) {
    takeOver(a, files_.as("thief"), "steady", stop, out_);
  });
  EXPECT_GT(out_.total(), 0);
  EXPECT_EQ(out_.count("PERMISSION_DENIED"), out_.total()) << out_.summary();
}

}  // namespace
}  // namespace tseasl::test
