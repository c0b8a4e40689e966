// tseasl-sim: simulated Warthogs in partially observed forests, planning through a tseasl-server.
//
//   tseasl-sim --server 127.0.0.1:50051 --profile default --seed 3 --render out/sim

#include "tseasl/sim/records.hpp"

#include "tseasl/client/channel_flags.hpp"
#include "tseasl/core/map_io.hpp"
#include "tseasl/core/terrain.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <mutex>
#include <thread>

namespace {

struct Options {
  std::string server = "127.0.0.1:50051";
  std::string profile = "default";
  int robots = 1;
  std::uint64_t seed = 1;
  double size = 100.0;
  double tree_cover = 0.08;
  int brush_max_cost = 140;
  std::string world_map;
  std::string elevation;
  bool hills = false;
  std::string start, goal;
  double range = 20.0;
  double terrain_noise = 0.0;
  tseasl::sim::RunOptions run;
  std::string csv;
  bool quiet = false;
  tseasl::client::ChannelOptions channel;
};

bool parsePose(const std::string& text, tseasl::Pose2& pose) {
  return std::sscanf(text.c_str(), "%lf,%lf,%lf", &pose.x, &pose.y, &pose.yaw) == 3;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "tseasl-sim: simulated robots in partially observed forests, planning through a tseasl-server"};
  Options o;
  app.add_option("--server", o.server, "tseasl-server address")->capture_default_str();
  tseasl::client::addChannelFlags(app, o.channel);
  app.add_option("--profile", o.profile, "Profile every robot uses")->capture_default_str();
  app.add_option("--robots", o.robots, "Robots at once, each in its own world (seed + k)")
      ->check(CLI::Range(1, 256));
  app.add_option("--seed", o.seed, "World seed")->capture_default_str();
  app.add_option("--size", o.size, "World side, m (generated forests)")->check(CLI::Range(30.0, 1000.0));
  app.add_option("--tree-cover", o.tree_cover, "Fraction of the world covered by trees")
      ->check(CLI::Range(0.0, 0.4));
  app.add_option("--brush-max-cost", o.brush_max_cost, "Highest brush cost (0: none)")
      ->check(CLI::Range(0, 252));
  app.add_option("--world-map", o.world_map, "A ROS map_server map as the hidden world instead of a forest");
  app.add_flag("--hills", o.hills,
               "Generated forests stand on seeded hills, ridges and gullies (the world's seed); the robot "
               "feels roll and pitch, slips downhill on side slopes, and the safety driver intervenes beyond "
               "its attitude limits");
  app.add_option("--elevation", o.elevation,
                 "The world's ground from an elevation file (.yaml as ../shared/data/terrain's), resampled "
                 "onto the world's cells");
  app.add_option("--slip", o.run.slip_per_metre,
                 "Sideways slip downhill, m per m driven at sin(roll) = 1 (0: none)")
      ->capture_default_str();
  app.add_option("--start", o.start, "Start x,y,yaw (default: west edge, middle)");
  app.add_option("--goal", o.goal, "Goal x,y,yaw (default: east edge, middle)");
  app.add_option("--range", o.range, "Sensor range, m")->check(CLI::Range(1.0, 200.0))->capture_default_str();
  app.add_option("--terrain-noise", o.terrain_noise,
                 "Standard deviation (cost units) of the sensor's terrain cost, drawn per cell and scan")
      ->check(CLI::Range(0.0, 252.0))
      ->capture_default_str();
  app.add_option("--cycle-period", o.run.cycle_period_s, "Simulated seconds per planning cycle")
      ->capture_default_str();
  app.add_flag("--real-time", o.run.real_time,
               "Pace each robot's cycles at one per cycle period of wall time, as a robot does (default: "
               "back to back, as fast as the server answers)");
  app.add_option("--max-cycles", o.run.max_cycles, "Give up after this many cycles")->capture_default_str();
  app.add_option("--max-expansions", o.run.max_expansions, "Expansion cap per cycle (0: none)");
  app.add_option("--deadline-ms", o.run.deadline_ms,
                 "Planning deadline per cycle, ms (0: the plugin's budget)");
  app.add_option("--render", o.run.render_dir, "Write a PNG per cycle into this folder");
  app.add_flag("--render-search", o.run.render_search, "Draw open (red) and closed (blue) nodes");
  app.add_option("--csv", o.csv, "Write the per-cycle records as CSV");
  bool forward_only = false;
  app.add_flag("--forward-only", forward_only,
               "Act as a robot that cannot reverse or turn in place: its hello asks for forward-only plans");
  bool no_recovery = false;
  app.add_flag("--no-recovery", no_recovery,
               "Without a path, stand still instead of turning in place or backing up");
  app.add_flag("--quiet", o.quiet, "Only the summary");
  CLI11_PARSE(app, argc, argv);
  o.run.recovery = !no_recovery;
  if (forward_only) o.run.motions = {false, false};

  const tseasl::RobotModel robot = tseasl::RobotModel::warthog();
  std::vector<tseasl::sim::Scenario> scenarios;
  try {
    for (int k = 0; k < o.robots; ++k) {
      tseasl::sim::Scenario sc;
      if (!o.world_map.empty()) {
        sc.world = tseasl::loadMap(o.world_map);
        const auto& g = sc.world.info();
        sc.start = {{g.origin_x + 5.0, g.origin_y + g.heightMetres() / 2, 0.0}, 0.0};
        sc.goal = {g.origin_x + g.widthMetres() - 5.0, g.origin_y + g.heightMetres() / 2, 0.0};
      } else {
        sc = tseasl::sim::forestScenario(o.seed + static_cast<std::uint64_t>(k), o.size, o.tree_cover,
                                         o.brush_max_cost, o.hills && o.elevation.empty());
      }
      if (!o.elevation.empty()) {
        tseasl::setElevationFrom(sc.world, tseasl::loadElevation(o.elevation));
      }
      if (!o.start.empty() && !parsePose(o.start, sc.start.pose))
        throw std::runtime_error("--start expects x,y,yaw");
      if (!o.goal.empty() && !parsePose(o.goal, sc.goal)) throw std::runtime_error("--goal expects x,y,yaw");
      scenarios.push_back(std::move(sc));
    }
  } catch (const std::exception& e) {
    std::cerr << "tseasl-sim: error: " << e.what() << "\n";
    return 2;
  }
  if (!o.run.render_dir.empty()) std::filesystem::create_directories(o.run.render_dir);

  std::unique_ptr<tseasl::client::Client> client_ptr;
  try {
    client_ptr = std::make_unique<tseasl::client::Client>(o.server, o.channel);
  } catch (const tseasl::client::ClientError& e) {
    std::cerr << "tseasl-sim: error: " << e.what() << "\n";
    return 2;
  }
  tseasl::client::Client& client = *client_ptr;
  if (!client.waitForConnected(std::chrono::seconds(10))) {
    std::cerr << "tseasl-sim: error: cannot reach the server at " << o.server << "\n";
    return 2;
  }
  std::mutex print;
  if (!o.quiet) {
    std::printf("%-8s %5s  %-24s %9s %9s %8s %8s %6s %6s\n", "robot", "cycle", "route", "t_now s",
                "t_prev' s", "mhd m", "plan ms", "speed", "interv");
  }
  std::vector<tseasl::sim::RunSummary> results(scenarios.size());
  std::vector<std::thread> threads;
  for (std::size_t k = 0; k < scenarios.size(); ++k) {
    threads.emplace_back([&, k] {
      tseasl::sim::World world(scenarios[k].world, o.range, {o.terrain_noise, o.seed + k});
      tseasl::sim::RunOptions ro = o.run;
      ro.profile = o.profile;
      ro.robot_id = "sim-" + std::to_string(k + 1);
      results[k] = tseasl::sim::runRobot(
          client, world, robot, scenarios[k].start, scenarios[k].goal, ro,
          [&](const tseasl::sim::CycleRecord& r) {
            if (o.quiet) return;
            std::lock_guard lock(print);
            std::printf("%-8s %5d  %-24s %9.2f %9.2f %8.3f %8.1f %6.2f %6d%s%s\n", r.robot_id.c_str(),
                        r.cycle, r.route.c_str(), r.cost_now, r.cost_prev_updated, r.mhd, r.plan_ms, r.speed,
                        r.interventions, r.error.empty() ? "" : "  ", r.error.c_str());
            std::fflush(stdout);
          });
    });
  }
  for (auto& t : threads) t.join();

  if (!o.csv.empty()) {
    std::ofstream csv(o.csv);
    tseasl::sim::writeCsvHeader(csv);
    for (const auto& r : results)
      for (const auto& rec : r.records) tseasl::sim::writeCsvRow(csv, rec);
  }
  bool all = true;
  std::printf("\nsummary (profile %s)\n", o.profile.c_str());
  for (const auto& r : results) {
    int zero = 0, above = 0, defined = 0, side_changes = 0, lost = 0, resumed = 0;
    double sum_above = 0.0;
    for (const auto& rec : r.records) {
      side_changes += rec.side_change > 0 ? 1 : 0;
      lost += rec.lost ? 1 : 0;
      resumed += rec.resumed ? 1 : 0;
      if (!rec.mhd_defined) continue;
      ++defined;
      if (rec.mhd == 0.0) ++zero;
      if (rec.mhd > 0.2) {
        ++above;
        sum_above += rec.mhd;
      }
    }
    std::printf(
        "  %s: %s after %d cycles, %.1f s, %.1f m; %d interventions (%d collisions, %d off track, %d "
        "attitude), %d near "
        "misses, %d recoveries, %.1f m in reverse and %d turns in place as planned; MHD exactly 0 on %d of "
        "%d cycles, %d above 0.2 m (mean %.2f m); %d side changes; %d lost cycles, %d resumed sessions\n",
        r.robot_id.c_str(), r.outcome.c_str(), r.cycles, r.time_s, r.distance_m, r.interventions,
        r.collisions, r.off_track, r.attitude, r.near_misses, r.recoveries, r.reverse_driven_m,
        r.turns_driven, zero, defined, above, above ? sum_above / above : 0.0, side_changes, lost, resumed);
    all = all && r.reached_goal;
  }
  if (!o.run.render_dir.empty()) std::printf("pictures in %s\n", o.run.render_dir.c_str());
  return all ? 0 : 1;
}
