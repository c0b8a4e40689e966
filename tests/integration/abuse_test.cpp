// Clients that misbehave against a real server, each on loopback and bounded in time, while a
// well-behaved robot keeps planning.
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

/// A counter's value on a metrics page (-1 when absent).
double metric(const std::string& page, const std::string& name) {
  const std::regex line("(^|\n)" + name + " ([0-9.e+]+)");
  std::smatch m;
  return std::regex_search(page, m, line) ? std::stod(m[2].str()) : -1.0;
}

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

}  // namespace
}  // namespace tseasl::test
