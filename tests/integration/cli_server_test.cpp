// The CLI against a real server: `tseasl profiles --server` and `tseasl plan --server` give what
// offline planning gives; the Prometheus page counts what the server did.

#include "integration_support.hpp"
#include "net.hpp"

#include "tseasl/core/map_io.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <nlohmann/json.hpp>

namespace tseasl::test {
namespace {

std::string cli(const std::string& args) {
  return binary("tseasl").string() + " " + args;
}

TEST(CliServer, ProfilesListsTheServersProfilesAndParameters) {
  ServerProcess server(defaultConfig());
  ASSERT_TRUE(server.running()) << server.startError();
  const auto out = run(cli("profiles --server " + server.address()));
  ASSERT_EQ(out.exit_code, 0) << out.output;
  for (const char* needle : {"default: search space keasl, arbiter tseasl, robot warthog", "lattice_baseline",
                             "tseasl_distance_threshold", "alpha = 0.95", "tseasl_keasl.so"}) {
    EXPECT_NE(out.output.find(needle), std::string::npos) << needle << " in\n" << out.output;
  }
  const auto refused = run(cli("profiles --server 127.0.0.1:1"));
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.output.find("UNAVAILABLE"), std::string::npos) << refused.output;
}

TEST(CliServer, HealthSaysServingUntilTheServerDrainsAndNamesAnUnreachableOne) {
  ServerProcess server(testConfig("faulty.yaml"), {"--replica-id", "replica-7"});
  ASSERT_TRUE(server.running()) << server.startError();
  const auto ok = run(cli("health --server " + server.address()));
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("SERVING"), std::string::npos) << ok.output;
  EXPECT_NE(server.log().find("as 'replica-7'"), std::string::npos) << server.log();
  // A cycle keeps the server draining for a while (the slow profile's 700 ms), answering
  // NOT_SERVING meanwhile.
  client::Client c(server.address());
  auto busy = c.navigate("busy", "slow");
  EXPECT_EQ(busy->helloAck().server_id(), "replica-7");
  sendWorld(*busy, smallForest(5), smallForestStart(), smallForestGoal());
  (void)busy->requestCycle();
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  ::kill(server.pid(), SIGTERM);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto draining = run(cli("health --server " + server.address() + " --timeout 1"));
  EXPECT_NE(draining.exit_code, 0) << draining.output;
  const auto none = run(cli("health --server 127.0.0.1:1 --timeout 1"));
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.output.find("UNAVAILABLE"), std::string::npos) << none.output;
}

TEST(CliServer, TlsFlagsOverrideTheConfigAndAreCheckedLikeIt) {
  const auto half = run(binary("tseasl-server").string() + " --config " + defaultConfig().string() +
                        " --listen 127.0.0.1:0 --metrics-listen off --tls-cert /nonexistent.pem");
  EXPECT_EQ(half.exit_code, 2);
  EXPECT_NE(half.output.find("cert_file and key_file go together"), std::string::npos) << half.output;
  const auto missing = run(binary("tseasl-server").string() + " --config " + defaultConfig().string() +
                           " --listen 127.0.0.1:0 --metrics-listen off --tls-cert /nonexistent.pem --tls-key "
                           "/nonexistent.key");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("/nonexistent.pem"), std::string::npos) << missing.output;
}

TEST(CliServer, PlanThroughTheServerGivesTheOfflinePlan) {
  ServerProcess server(defaultConfig());
  ASSERT_TRUE(server.running()) << server.startError();
  const auto dir = scratchDir("cli-server");
  saveRosMap(smallForest(21), (dir / "forest.yaml").string());
  const std::string query =
      " --map " + (dir / "forest.yaml").string() + " --start 4,20,0 --goal 36,20,0 --json";
  const auto offline =
      run(cli("plan --config " + defaultConfig().string() + " --search-space keasl" + query));
  const auto remote = run(cli("plan --server " + server.address() + " --profile default" + query));
  ASSERT_EQ(offline.exit_code, 0) << offline.output;
  ASSERT_EQ(remote.exit_code, 0) << remote.output;
  const auto a = nlohmann::json::parse(lastLine(offline.output));
  const auto b = nlohmann::json::parse(lastLine(remote.output));
  EXPECT_EQ(b["status"], "ok");
  EXPECT_EQ(b["search_space"], "keasl");
  EXPECT_EQ(b["plugin"], "keasl");
  EXPECT_EQ(b["collision_free"], true);
  // The searches ran to completion, so they are the same search.
  EXPECT_EQ(a["final_eps"], 1.0);
  EXPECT_EQ(b["final_eps"], 1.0);
  EXPECT_DOUBLE_EQ(a["duration_s"].get<double>(), b["duration_s"].get<double>());
  EXPECT_DOUBLE_EQ(a["length_m"].get<double>(), b["length_m"].get<double>());
  EXPECT_EQ(a["expansions"], b["expansions"]);
  const auto unknown = run(cli("plan --server " + server.address() + " --profile nope" + query));
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.output.find("NOT_FOUND"), std::string::npos) << unknown.output;
  std::filesystem::remove_all(dir);
}

TEST(CliServer, PrometheusMetricsCountSessionsCyclesRoutesAndErrors) {
  const int port = freePort();
  ServerProcess server(defaultConfig(), {"--metrics-listen", "127.0.0.1:" + std::to_string(port)});
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client c(server.address());
  auto s = c.navigate("counted", "default");
  sendWorld(*s, smallForest(8), smallForestStart(), smallForestGoal());
  ASSERT_TRUE(s->cycle().ok());
  ASSERT_TRUE(s->cycle().ok());
  s->sendRaw(v1::ClientMessage{});  // an INVALID_ARGUMENT
  ASSERT_TRUE(s->next(std::chrono::seconds(10)).has_value());
  const std::string page = fetchMetrics(port);
  EXPECT_NE(page.find("tseasl_sessions 1"), std::string::npos) << page;
  EXPECT_NE(page.find("tseasl_cycles_total 2"), std::string::npos) << page;
  EXPECT_NE(page.find("tseasl_decisions_total{route=\"first_cycle\"} 1"), std::string::npos) << page;
  EXPECT_NE(page.find("tseasl_errors_total{code=\"INVALID_ARGUMENT\"} 1"), std::string::npos) << page;
  EXPECT_NE(page.find("tseasl_cycle_latency_ms_count 2"), std::string::npos) << page;
}

}  // namespace
}  // namespace tseasl::test
