// A fleet on loopback: three tseasl-server replicas behind nginx (deploy/nginx/tseasl.conf with
// its ports rewritten), twelve simulated robots (tseasl-sim, paced at 1 Hz) driving through
// forests through the balancer. One replica is killed mid-run; then the replicas restart one
// after the other. Every process is real, bounded in time, and stopped by the test on every path.

#include "integration_support.hpp"
#include "net.hpp"
#include "nginx_process.hpp"

#include <fstream>
#include <iostream>
#include <regex>
#include <set>
#include <sstream>

namespace tseasl::test {
namespace {

using namespace std::chrono_literals;

class Fleet : public ::testing::Test {
 protected:
  static constexpr int kReplicas = 3;
  static constexpr int kRobots = 12;

  void SetUp() override {
    if (!NginxProcess::available()) {
      GTEST_SKIP() << "nginx is not installed (scripts/install-deps.sh installs it)";
    }
    dir_ = scratchDir("fleet");
    for (int k = 0; k < kReplicas; ++k) {
      ports_.push_back(freePort());
      metrics_ports_.push_back(freePort());
    }
    replicas_.resize(kReplicas);
    for (int k = 0; k < kReplicas; ++k) startReplica(k);
    startNginx();
  }
  void TearDown() override {
    sim_.reset();
    nginx_.reset();
    replicas_.clear();
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }

  void startReplica(int k) {
    replicas_[k] = std::make_unique<ServerProcess>(
        defaultConfig(),
        std::vector<std::string>{"--listen", "127.0.0.1:" + std::to_string(ports_[k]), "--metrics-listen",
                                 "127.0.0.1:" + std::to_string(metrics_ports_[k]), "--planning-threads", "1",
                                 "--replica-id", "r" + std::to_string(k + 1)});
    ASSERT_TRUE(replicas_[k]->running()) << replicas_[k]->startError();
  }

  void startNginx() {
    nginx_ = std::make_unique<NginxProcess>(dir_ / "nginx", ports_);
    ASSERT_TRUE(nginx_->running()) << nginx_->log();
    nginx_port_ = std::stoi(nginx_->address().substr(nginx_->address().rfind(':') + 1));
  }

  void startSim(double size, std::uint64_t seed) {
    sim_ = std::make_unique<ChildProcess>(
        std::vector<std::string>{
            binary("tseasl-sim").string(), "--server", "127.0.0.1:" + std::to_string(nginx_port_), "--robots",
            std::to_string(kRobots), "--size", std::to_string(size), "--seed", std::to_string(seed), "--csv",
            (dir_ / "cycles.csv").string(), "--quiet", "--real-time"},
        std::map<std::string, std::string>{}, dir_ / "sim.log");
  }

  [[nodiscard]] double replicaMetric(int k, const std::string& name) const {
    return metric(fetchMetrics(metrics_ports_[k]), name);
  }
  [[nodiscard]] double totalCycles() const {
    double sum = 0.0;
    for (int k = 0; k < kReplicas; ++k) sum += std::max(0.0, replicaMetric(k, "tseasl_cycles_total"));
    return sum;
  }
  /// Waits until the replicas together answered `cycles` more cycles than now.
  bool waitForCycles(double cycles, std::chrono::seconds timeout) {
    const double target = totalCycles() + cycles;
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < until) {
      if (totalCycles() >= target) return true;
      if (!sim_->alive()) return false;
      std::this_thread::sleep_for(100ms);
    }
    return false;
  }
  std::string logs() const {
    std::string out = "--- sim\n" + sim_->output() + "\n--- nginx\n" + nginx_->log();
    for (const auto& r : replicas_) {
      if (r) out += "\n--- replica\n" + r->log().substr(0, 3000);
    }
    return out;
  }
  /// Sessions per replica, once all the robots have one.
  std::vector<int> sessionSpread() {
    std::vector<int> spread(kReplicas, 0);
    for (int tries = 0; tries < 100; ++tries) {
      int total = 0;
      for (int k = 0; k < kReplicas; ++k) {
        spread[k] = static_cast<int>(replicaMetric(k, "tseasl_sessions"));
        total += spread[k];
      }
      if (total == kRobots) break;
      std::this_thread::sleep_for(50ms);
    }
    return spread;
  }

  /// The run's figures per robot, checked against the bounds; prints them.
  void checkRun(int max_lost, const std::set<std::string>& moved_from) {
    const auto code = sim_->wait(240s);
    ASSERT_TRUE(code.has_value()) << "the robots did not finish in time\n" << logs();
    EXPECT_EQ(*code, 0) << "every robot reaches its goal\n" << logs();
    const auto rows = readCsv(dir_ / "cycles.csv");
    ASSERT_FALSE(rows.empty());
    std::map<std::string, int> lost, resumed, interventions, cycles;
    std::map<std::string, std::string> last_server;
    std::map<std::string, bool> last_answered;
    int resumed_kept = 0, resumed_unchanged = 0;
    for (const auto& row : rows) {
      const std::string& robot = row.at("robot");
      ++cycles[robot];
      // Every cycle is answered, late (lost) at worst: none fails because its stream broke.
      EXPECT_NE(row.at("route"), "error") << robot << " cycle " << row.at("cycle") << ": " << row.at("error");
      if (row.at("lost") == "1") {
        ++lost[robot];
        // What a lost cycle looked like, for the failure's reader.
        std::cout << "lost: " << robot << " cycle " << row.at("cycle") << " on " << row.at("server")
                  << " (before " << last_server[robot] << "), route " << row.at("route") << ", round trip "
                  << row.at("round_trip_ms") << " ms, cycle " << row.at("cycle_ms") << " ms, plan "
                  << row.at("plan_ms") << " ms, heuristic " << row.at("heuristic") << ", resumed "
                  << row.at("resumed") << ", error '" << row.at("error") << "'\n";
      }
      interventions[robot] = std::stoi(row.at("interventions"));
      const std::string before = last_server[robot];
      last_server[robot] = row.at("server");
      // The map the robot's trajectory was planned on: the last answered cycle's.
      const bool planned_on_last_patch = last_answered[robot];
      last_answered[robot] = row.at("route") != "lost" && row.at("route") != "error";
      if (row.at("resumed") != "1") continue;
      ++resumed[robot];
      SCOPED_TRACE(robot + " cycle " + row.at("cycle"));
      EXPECT_TRUE(moved_from.contains(before) || moved_from.empty()) << "resumed off " << before;
      // A killed replica stays away; a restarted one may take its own robots back (paced robots
      // ask for their next cycle after it has restarted).
      if (!moved_from.empty()) {
        EXPECT_NE(row.at("server"), before) << "on another replica";
      }
      // The first cycle on the new replica arbitrates against what the robot follows.
      EXPECT_NE(row.at("route"), "first_cycle");
      EXPECT_EQ(row.at("mhd_defined"), "1");
      if (row.at("patch_cells") == "0" && planned_on_last_patch) {
        ++resumed_unchanged;
        // On an unchanged map nothing collides with the guidance: it is kept, or replaced only
        // by a plan cheaper by the arbiter's factor (as the old replica would have done).
        EXPECT_EQ(row.at("prev_collided"), "0") << "nothing new to collide with";
        if (row.at("route") != "previous_kept") {
          EXPECT_EQ(row.at("route"), "new_cheaper");
          EXPECT_LT(std::stod(row.at("cost_now")),
                    std::stod(row.at("alpha")) * std::stod(row.at("cost_prev_updated")));
        } else {
          EXPECT_EQ(std::stod(row.at("mhd")), 0.0);
        }
      }
      resumed_kept += row.at("route") == "previous_kept" && std::stod(row.at("mhd")) == 0.0 ? 1 : 0;
    }
    // One replica at a time is down, so the balancer always has a live one to send a stream to.
    // (With max_fails=1 nginx said "no live upstreams" for seconds in a rolling restart: it
    // clears a failure only when a stream on the replica completes, at its mission's end.)
    EXPECT_EQ(nginx_->log().find("no live upstreams"), std::string::npos) << nginx_->log();
    int total_resumed = 0;
    for (const auto& [robot, n] : cycles) {
      SCOPED_TRACE(robot);
      EXPECT_LE(lost[robot], max_lost);
      EXPECT_EQ(interventions[robot], 0);
      total_resumed += resumed[robot];
      std::cout << robot << ": " << n << " cycles, " << lost[robot] << " lost, " << resumed[robot]
                << " resumed\n";
    }
    std::cout << total_resumed << " resumed sessions, " << resumed_kept
              << " of them previous_kept with MHD 0 on their first cycle (" << resumed_unchanged
              << " with an unchanged map)\n";
    resumed_total_ = total_resumed;
  }

  std::filesystem::path dir_;
  std::vector<int> ports_, metrics_ports_;
  int nginx_port_ = 0;
  std::vector<std::unique_ptr<ServerProcess>> replicas_;
  std::unique_ptr<NginxProcess> nginx_;
  std::unique_ptr<ChildProcess> sim_;
  int resumed_total_ = 0;
};

TEST_F(Fleet, AKilledReplicasRobotsResumeOnTheOthersWithoutAFlip) {
  startSim(80.0, 51);  // worlds without an intervention when nothing fails
  ASSERT_TRUE(waitForCycles(kRobots * 3, 60s)) << logs();
  const auto spread = sessionSpread();
  std::cout << "sessions per replica: " << spread[0] << " " << spread[1] << " " << spread[2] << "\n";
  EXPECT_LE(*std::max_element(spread.begin(), spread.end()) - *std::min_element(spread.begin(), spread.end()),
            1)
      << "least connections spreads the streams";
  const int on_killed = spread[1];
  replicas_[1]->kill();
  checkRun(2, {"r2"});
  EXPECT_EQ(resumed_total_, on_killed) << "every robot of the killed replica resumed once, no other";
}

TEST_F(Fleet, ARollingRestartLosesAtMostOneCyclePerRobot) {
  startSim(100.0, 42);  // worlds without an intervention when nothing fails (41's first robot needs one)
  ASSERT_TRUE(waitForCycles(kRobots * 3, 60s)) << logs();
  for (int k = 0; k < kReplicas; ++k) {
    const auto code = replicas_[k]->terminate();
    ASSERT_TRUE(code.has_value()) << "replica " << k + 1 << " did not drain";
    EXPECT_EQ(*code, 0);
    startReplica(k);
    // The documented procedure (README, "Running a fleet"): the next replica drains once this
    // one serves again; nginx sends it streams at once.
    ASSERT_TRUE(waitForCycles(kRobots, 60s)) << "the robots finished before the restarts did\n" << logs();
  }
  checkRun(1, {});
  EXPECT_GE(resumed_total_, kRobots / kReplicas) << "the drained replicas' robots moved";
}

}  // namespace
}  // namespace tseasl::test
