// End to end on loopback: a real roscore on a free port, the fake Warthog (a ROS node that
// publishes odometry and a rolling cost map of a world and drives what it is commanded), the real
// server with the default configuration, and the adapter in tracking mode. Every process the test
// starts, it stops.

#include "child_process.hpp"
#include "net.hpp"
#include "server_process.hpp"

#include "tseasl/core/forest.hpp"
#include "tseasl/core/map_io.hpp"

#include <gtest/gtest.h>

#include <iostream>
#include <sstream>

namespace tseasl::test {
namespace {

using namespace std::chrono_literals;

struct Event {
  std::string kind;
  double t = 0.0;
  std::vector<std::string> fields;
};

/// The fake Warthog's event lines so far.
std::vector<Event> events(const ChildProcess& fake) {
  std::vector<Event> out;
  std::istringstream in(fake.output());
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    Event e;
    if (!(ls >> e.kind >> e.t)) continue;
    for (std::string f; ls >> f;) e.fields.push_back(f);
    out.push_back(std::move(e));
  }
  return out;
}

/// The last odometry speed reported at or before `t` (or the last one).
double speedAt(const std::vector<Event>& ev, double t) {
  double v = -1.0;
  for (const auto& e : ev)
    if (e.kind == "odom" && e.t <= t && e.fields.size() >= 4) v = std::stod(e.fields[3]);
  return v;
}

class WarthogE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = scratchDir("e2e-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    ros_port_ = freePort();
    env_ = {{"ROS_MASTER_URI", "http://127.0.0.1:" + std::to_string(ros_port_)},
            {"ROS_HOSTNAME", "127.0.0.1"},
            {"ROS_HOME", dir_.string()},
            {"ROS_LOG_DIR", (dir_ / "log").string()}};
    roscore_ = std::make_unique<ChildProcess>(
        std::vector<std::string>{"roscore", "-p", std::to_string(ros_port_)}, env_, dir_ / "roscore.log");
    for (int k = 0; k < 300 && !acceptsConnections(ros_port_); ++k) std::this_thread::sleep_for(50ms);
    ASSERT_TRUE(acceptsConnections(ros_port_)) << roscore_->output();

    server_port_ = freePort();
    startServer();
    ForestOptions o;
    o.width_m = 40.0;
    o.height_m = 40.0;
    o.tree_cover = 0.04;
    o.seed = 12;
    o.keep_clear = {{4.0, 20.0, 3.0}, {36.0, 20.0, 3.0}};
    saveRosMap(generateForest(o), dir_ / "world.yaml");
    std::ofstream(dir_ / "adapter.yaml") << "server: \"127.0.0.1:" << server_port_ << "\"\n"
                                         << "robot_id: warthog-e2e\ntrack: true\nstaleness_s: 2.0\n"
                                         << "elevation_topic: /elevation\n";  // the default backoff
  }
  void TearDown() override {
    adapter_.reset();
    fake_.reset();
    server_.reset();
    roscore_.reset();  // SIGINT: roscore stops its master and rosout
    std::filesystem::remove_all(dir_);
  }
  void startServer() {
    server_ = std::make_unique<ServerProcess>(
        std::filesystem::path(TSEASL_SOURCE_DIR) / "deploy/config/default.yaml",
        std::vector<std::string>{"--listen", "127.0.0.1:" + std::to_string(server_port_)});
    ASSERT_TRUE(server_->running()) << server_->startError();
  }
  void startRobot(double estop_at, double estop_for, const std::string& x = "4", const std::string& yaw = "0",
                  const std::string& slope_deg = "0") {
    fake_ = std::make_unique<ChildProcess>(
        std::vector<std::string>{binary("tseasl_fake_warthog").string(), "--world",
                                 (dir_ / "world.pgm").string(), "--x", x, "--y", "20", "--yaw", yaw,
                                 "--goal-x", "36", "--goal-y", "20", "--estop-at", std::to_string(estop_at),
                                 "--estop-for", std::to_string(estop_for), "--slope", slope_deg},
        env_, dir_ / "fake.log");
    adapter_ =
        std::make_unique<ChildProcess>(std::vector<std::string>{binary("tseasl-warthog-adapter").string(),
                                                                "--config", (dir_ / "adapter.yaml").string()},
                                       env_, dir_ / "adapter.log");
  }
  /// Waits up to `timeout` for the fake Warthog to report that it reached its goal.
  bool waitForGoal(std::chrono::seconds timeout) {
    return waitFor(
        [](const std::vector<Event>& ev) {
          return std::any_of(ev.begin(), ev.end(), [](const Event& e) { return e.kind == "goal_reached"; });
        },
        timeout);
  }
  /// Waits until `pred(events)` holds or the timeout passes.
  template <class Pred>
  bool waitFor(Pred pred, std::chrono::seconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < until) {
      if (pred(events(*fake_))) return true;
      std::this_thread::sleep_for(100ms);
    }
    return false;
  }
  std::string logs() const {
    return "--- fake\n" + (fake_ ? fake_->output().substr(0, 4000) : "") + "\n--- adapter\n" +
           (adapter_ ? adapter_->output() : "") + "\n--- server\n" + (server_ ? server_->log() : "");
  }

  std::filesystem::path dir_;
  int ros_port_ = 0, server_port_ = 0;
  std::map<std::string, std::string> env_;
  std::unique_ptr<ChildProcess> roscore_, fake_, adapter_;
  std::unique_ptr<ServerProcess> server_;
};

TEST_F(WarthogE2E, TheRobotReachesItsGoalAndAnEstopStopsIt) {
  startRobot(8.0, 5.0);  // e-stop engaged from t = 8 s to 13 s
  const bool reached = waitForGoal(120s);
  const auto ev = events(*fake_);
  ASSERT_TRUE(reached) << logs();
  int paths = 0, trajs = 0;
  for (const auto& e : ev) {
    if (e.kind == "path" && e.fields.at(0) != "0") {
      ++paths;
      EXPECT_EQ(e.fields.at(1), "1") << "bad path: " << e.fields.at(2);
    }
    if (e.kind == "traj" && e.fields.at(0) != "0") {
      ++trajs;
      EXPECT_EQ(e.fields.at(1), "1") << "bad trajectory: " << e.fields.at(2);
      EXPECT_GT(std::stod(e.fields.at(3)), 0.5) << "the trajectory carries its speeds";
    }
  }
  EXPECT_GT(paths, 3);
  EXPECT_GT(trajs, 3);
  for (const auto& e : ev) {
    if (e.kind == "path" && e.fields.at(0) != "0") {
      EXPECT_EQ(std::stod(e.fields.at(3)), 0.0) << "flat ground";
    }
  }
  // The e-stop: commands stop, the robot brakes (max 2 m/s^2) and stands still until released.
  // (Moving at all: how fast it is by then depends on how soon the first plan came, slower in a
  // sanitizer build.)
  EXPECT_GT(speedAt(ev, 7.9), 0.05) << "moving before the e-stop";
  EXPECT_LT(speedAt(ev, 12.9), 0.01) << "stopped under the e-stop";
  // An external local planner following the path stops too: the e-stop publishes an empty path,
  // and no other until its release.
  EXPECT_TRUE(std::any_of(ev.begin(), ev.end(), [](const Event& e) {
    return e.kind == "path" && e.t >= 8.0 && e.t < 9.0 && e.fields.at(0) == "0";
  })) << logs();
  EXPECT_FALSE(std::any_of(
      ev.begin(), ev.end(),
      [](const Event& e) { return e.kind == "path" && e.t > 8.5 && e.t < 12.9 && e.fields.at(0) != "0"; }))
      << "no trajectory under the e-stop\n"
      << logs();
  double after = 0.0;
  for (const auto& e : ev)
    if (e.kind == "odom" && e.t > 13.0 && e.t < 20.0) after = std::max(after, std::stod(e.fields.at(3)));
  EXPECT_GT(after, 0.3) << "moving again after the release";
}

TEST_F(WarthogE2E, TheElevationImageReachesThePlannerAndThePathCarriesTheAttitude) {
  // The ground rises 10 degrees towards the goal; the fake publishes its elevation with every
  // grid (sensor_msgs/Image, 32FC1). The paths' orientations then hold the planned pitch.
  startRobot(-1.0, 0.0, "4", "0", "10");
  const bool reached = waitForGoal(120s);
  const auto ev = events(*fake_);
  ASSERT_TRUE(reached) << logs();
  double pitch = 0.0;
  for (const auto& e : ev) {
    if (e.kind == "path" && e.fields.at(0) != "0") pitch = std::max(pitch, std::stod(e.fields.at(3)));
  }
  EXPECT_GT(pitch, 5.0) << logs();
  EXPECT_LT(pitch, 12.0);
}

TEST_F(WarthogE2E, ARobotFacingTheMapEdgeTurnsOrBacksAwayAsPlannedAndReachesItsGoal) {
  // 0.44 m from the west edge, facing it: no forward motion leaves the pose. The adapter says the
  // Warthog reverses and turns in place; the plans do, with signed speeds and yaw rates on the
  // wire, and the adapter's tracking follows them.
  startRobot(-1.0, 0.0, "1.2", "3.14159");
  const bool reached = waitForGoal(120s);
  const auto ev = events(*fake_);
  ASSERT_TRUE(reached) << logs();
  bool planned_manoeuvre = false;
  for (const auto& e : ev) {
    if (e.kind != "traj" || e.fields.at(0) == "0") continue;
    EXPECT_EQ(e.fields.at(1), "1") << "bad trajectory: " << e.fields.at(2);
    const double vmin = std::stod(e.fields.at(4));
    const double spin = std::stod(e.fields.at(5));
    planned_manoeuvre = planned_manoeuvre || vmin < -0.05 || spin > 0.05;
  }
  EXPECT_TRUE(planned_manoeuvre)
      << "a trajectory that reverses (v < 0) or turns in place (v = 0, omega != 0)\n"
      << logs();
}

TEST_F(WarthogE2E, TheRobotStopsWhileTheServerIsGoneAndGoesOnWhenItIsBack) {
  startRobot(-1.0, 0.0);
  ASSERT_TRUE(waitFor([](const std::vector<Event>& ev) { return speedAt(ev, 1e9) > 0.8; }, 60s)) << logs();
  server_.reset();  // SIGKILL: the server is gone without a goodbye
  const double killed = events(*fake_).back().t;
  ASSERT_TRUE(
      waitFor([&](const std::vector<Event>& ev) { return !ev.empty() && ev.back().t > killed + 5.0; }, 30s));
  auto ev = events(*fake_);
  EXPECT_LT(speedAt(ev, killed + 5.0), 0.01) << "stopped within the staleness limit and the braking\n"
                                             << logs();
  EXPECT_TRUE(std::any_of(ev.begin(), ev.end(), [&](const Event& e) {
    return e.kind == "path" && e.t > killed && e.fields.at(0) == "0";
  })) << "an empty path is published when the trajectory goes stale";
  // Down for several seconds, long enough for every backoff to reach its maximum.
  startServer();  // the same port: the adapter reconnects and resends map, state and goal
  const double back = events(*fake_).back().t;
  ASSERT_TRUE(waitFor(
      [&](const std::vector<Event>& e) {
        return std::any_of(e.begin(), e.end(), [&](const Event& x) {
          return x.kind == "path" && x.t > back && x.fields.at(0) != "0";
        });
      },
      30s))
      << logs();
  ev = events(*fake_);
  const auto first = std::find_if(ev.begin(), ev.end(), [&](const Event& x) {
    return x.kind == "path" && x.t > back && x.fields.at(0) != "0";
  });
  const double gap = first->t - back;
  std::cout << "paths again " << gap << " s after the server was back\n";
  RecordProperty("gap_s", std::to_string(gap));
  // The channel's backoff is at most 2 s, a planning cycle 1 s; before the wait-for-ready hello
  // off the control loop's lock it took 13.8 s.
  EXPECT_LT(gap, 4.0) << logs();
  const bool reached = waitForGoal(120s);
  EXPECT_TRUE(reached) << logs();
  ev = events(*fake_);
  double after = 0.0;
  for (const auto& e : ev)
    if (e.kind == "odom" && e.t > killed + 5.0) after = std::max(after, std::stod(e.fields.at(3)));
  EXPECT_GT(after, 0.5) << "moving again once the server is back";
}

}  // namespace
}  // namespace tseasl::test
