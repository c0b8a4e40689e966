// The stability experiment of the paper, in closed loop over gRPC: the same seeded forests,
// starts and goals for every profile (KEASL baseline, TSEASL at several alphas, the distance
// threshold, adaptive alpha), simulated robots that see 20 m, one planning cycle per simulated
// second, searches bounded by an expansion cap (never by wall-clock time). Writes the paper's
// Table 1 with more columns (Markdown, JSON), the per-cycle CSV, and the two box plots.
//
//   tseasl_stability                                  # the full experiment (minutes)
//   tseasl_stability --profiles keasl_baseline,tseasl_0.95 --worlds 2 --out /tmp/stab

#include "server_process.hpp"

#include "tseasl/client/channel_flags.hpp"
#include "tseasl/sim/records.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

namespace {

using tseasl::sim::CycleRecord;
using tseasl::sim::RunSummary;

struct Options {
  std::string server;
  tseasl::client::ChannelOptions channel;
  std::string config = std::string(TSEASL_SOURCE_DIR) + "/bench/stability/experiment.yaml";
  std::vector<std::string> profiles = {
      "keasl_baseline", "tseasl_0.95", "tseasl_0.96",  "tseasl_0.97",
      "tseasl_0.98",    "tseasl_0.99", "tseasl_0.999", "tseasl_distance_threshold",
      "tseasl_adaptive"};
  int worlds = 46;
  std::uint64_t first_seed = 1;
  int min_cycles = 1747;
  std::uint64_t max_expansions = 150000;
  double size = 100.0;
  double tree_cover = 0.05;
  int brush_max_cost = 140;
  double range = 20.0;
  double terrain_noise = 0.0;
  bool hills = false;
  int max_cycles = 250;
  int parallel = 2;
  std::string out = std::string(TSEASL_SOURCE_DIR) + "/bench/results/stability";
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::round(q * static_cast<double>(v.size() - 1)))];
}

struct ProfileStats {
  std::string profile;
  int runs = 0, reached = 0, cycles = 0, errors = 0;
  int mhd_defined = 0, mhd_zero = 0, mhd_above = 0;
  int mhd_above_1m = 0;  // route switches rather than drifts: shows what the mean above 0.2 m hides
  double mhd_above_mean = 0.0, mhd_mean = 0.0;
  // The MHDs above 0.2 m split by whether the guidance the robot had still was collision-free
  // (a change the planner chose) or collided with newly seen obstacles (one the world forced).
  int mhd_above_free = 0, mhd_above_blocked = 0;
  double mhd_above_free_mean = 0.0, mhd_above_blocked_mean = 0.0;
  // Cycles whose new guidance passes a known obstacle on the other side than the guidance before.
  int side_defined = 0, side_changes = 0, side_changes_free = 0;
  int interventions = 0, near_misses = 0, recoveries = 0, attitude_interventions = 0;
  double max_roll_deg = 0.0, max_pitch_deg = 0.0;
  double distance_to_prev_p95 = 0.0, distance_to_prev_max = 0.0;
  double distance_km = 0.0, mean_time_to_goal = 0.0, mean_path_length = 0.0;
  double plan_p50 = 0.0, plan_p95 = 0.0;
  std::map<std::string, int> routes;
};

ProfileStats summarise(const std::string& profile, const std::vector<RunSummary>& runs) {
  ProfileStats s;
  s.profile = profile;
  std::vector<double> plan, to_prev;
  double above_sum = 0.0, all_sum = 0.0, time_sum = 0.0, length_sum = 0.0;
  double free_sum = 0.0, blocked_sum = 0.0;
  for (const auto& r : runs) {
    ++s.runs;
    s.interventions += r.interventions;
    s.attitude_interventions += r.attitude;
    s.max_roll_deg = std::max(s.max_roll_deg, r.max_roll_deg);
    s.max_pitch_deg = std::max(s.max_pitch_deg, r.max_pitch_deg);
    s.recoveries += r.recoveries;
    s.near_misses += r.near_misses;
    s.distance_km += r.distance_m / 1000.0;
    if (r.reached_goal) {
      ++s.reached;
      time_sum += r.time_s;
      length_sum += r.distance_m;
    }
    for (const auto& c : r.records) {
      if (!c.error.empty()) {
        ++s.errors;
        continue;
      }
      ++s.cycles;
      ++s.routes[c.route];
      plan.push_back(c.plan_ms);
      if (c.distance_to_prev >= 0.0) to_prev.push_back(c.distance_to_prev);
      if (c.side_change >= 0) {
        ++s.side_defined;
        s.side_changes += c.side_change;
        if (c.prev_blocked == 0) s.side_changes_free += c.side_change;
      }
      if (!c.mhd_defined) continue;
      ++s.mhd_defined;
      all_sum += c.mhd;
      if (c.mhd == 0.0) ++s.mhd_zero;
      if (c.mhd > 0.2) {
        ++s.mhd_above;
        above_sum += c.mhd;
        if (c.prev_blocked == 1) {
          ++s.mhd_above_blocked;
          blocked_sum += c.mhd;
        } else if (c.prev_blocked == 0) {
          ++s.mhd_above_free;
          free_sum += c.mhd;
        }
      }
      if (c.mhd > 1.0) ++s.mhd_above_1m;
    }
  }
  s.mhd_above_mean = s.mhd_above ? above_sum / s.mhd_above : 0.0;
  s.mhd_mean = s.mhd_defined ? all_sum / s.mhd_defined : 0.0;
  s.mhd_above_free_mean = s.mhd_above_free ? free_sum / s.mhd_above_free : 0.0;
  s.mhd_above_blocked_mean = s.mhd_above_blocked ? blocked_sum / s.mhd_above_blocked : 0.0;
  s.mean_time_to_goal = s.reached ? time_sum / s.reached : 0.0;
  s.mean_path_length = s.reached ? length_sum / s.reached : 0.0;
  s.plan_p50 = percentile(plan, 0.5);
  s.plan_p95 = percentile(plan, 0.95);
  s.distance_to_prev_p95 = percentile(to_prev, 0.95);
  s.distance_to_prev_max = to_prev.empty() ? 0.0 : *std::max_element(to_prev.begin(), to_prev.end());
  return s;
}

double perKm(int n, double km) {
  return km > 0.0 ? n / km : 0.0;
}

std::string table(const std::vector<ProfileStats>& stats) {
  std::ostringstream md;
  md << "| profile | cycles | mean MHD > 0.2 m (m) | MHDs > 0.2 m | MHD = 0 | MHDs > 1 m | mean MHD (m) "
        "| MHDs > 0.2 m, t_prev free: n (mean m) | MHDs > 0.2 m, t_prev blocked: n (mean m) "
        "| side changes (t_prev free) "
        "| interventions / km | near misses / km | attitude interventions | max roll / pitch (deg) "
        "| distance to t_prev p95 / max (m) "
        "| reached | mean time to goal (s) | mean path (m) | plan p50 / p95 (ms) | routes |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  char buf[512];
  for (const auto& s : stats) {
    std::string routes;
    for (const auto& [r, n] : s.routes) {
      std::snprintf(buf, sizeof buf, "%s%s %.0f%%", routes.empty() ? "" : ", ", r.c_str(),
                    100.0 * n / std::max(1, s.cycles));
      routes += buf;
    }
    // The numbers have a bounded width; the names (the profile's and the routes') go around them.
    std::snprintf(buf, sizeof buf,
                  " | %d | %.3f | %d | %d (%.0f%%) | %d | %.3f | %d (%.3f) | %d (%.3f) | %d (%d) | %.2f | "
                  "%.2f | %d | %.1f / %.1f | %.2f / %.2f | %d / %d | %.1f | %.1f | %.0f / %.0f | ",
                  s.cycles, s.mhd_above_mean, s.mhd_above, s.mhd_zero,
                  100.0 * s.mhd_zero / std::max(1, s.mhd_defined), s.mhd_above_1m, s.mhd_mean,
                  s.mhd_above_free, s.mhd_above_free_mean, s.mhd_above_blocked, s.mhd_above_blocked_mean,
                  s.side_changes, s.side_changes_free, perKm(s.interventions, s.distance_km),
                  perKm(s.near_misses, s.distance_km), s.attitude_interventions, s.max_roll_deg,
                  s.max_pitch_deg, s.distance_to_prev_p95, s.distance_to_prev_max, s.reached, s.runs,
                  s.mean_time_to_goal, s.mean_path_length, s.plan_p50, s.plan_p95);
    md << "| " << s.profile << buf << routes << " |\n";
  }
  return md.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tseasl_stability: the paper's stability experiment through a tseasl-server"};
  Options o;
  app.add_option("--server", o.server, "Use this running server (default: start one with --config)");
  tseasl::client::addChannelFlags(app, o.channel);
  app.add_option("--config", o.config, "Configuration of the server it starts")->capture_default_str();
  app.add_option("--profiles", o.profiles, "Profiles, in table order")->delimiter(',');
  app.add_option("--worlds", o.worlds, "Seeded forests (start west, goal east) per profile")
      ->capture_default_str();
  app.add_option("--first-seed", o.first_seed, "Seed of the first forest")->capture_default_str();
  app.add_option("--min-cycles", o.min_cycles, "Warn when a profile has fewer planning cycles")
      ->capture_default_str();
  app.add_option("--max-expansions", o.max_expansions, "Expansion cap per cycle")->capture_default_str();
  app.add_option("--size", o.size, "Forest side, m")->capture_default_str();
  app.add_option("--tree-cover", o.tree_cover, "Fraction covered by trees")->capture_default_str();
  app.add_option("--range", o.range, "Sensor range, m")->capture_default_str();
  app.add_option("--terrain-noise", o.terrain_noise,
                 "Standard deviation (cost units) of the sensor's terrain cost, drawn per cell and scan")
      ->check(CLI::Range(0.0, 252.0))
      ->capture_default_str();
  app.add_flag(
      "--hills", o.hills,
      "The forests stand on seeded hills, ridges and gullies (the robot's attitude, slip and attitude "
      "interventions come into play)");
  app.add_option("--max-cycles", o.max_cycles, "Cycle limit per run")->capture_default_str();
  app.add_option("--parallel", o.parallel, "Robots driven at once")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--out", o.out, "Output folder")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  std::unique_ptr<tseasl::test::ServerProcess> own;
  std::string address = o.server;
  if (address.empty()) {
    own = std::make_unique<tseasl::test::ServerProcess>(o.config,
                                                        std::vector<std::string>{"--log-level", "warn"});
    if (!own->running()) {
      std::fprintf(stderr, "tseasl_stability: %s\n", own->startError().c_str());
      return 2;
    }
    address = own->address();
  }
  tseasl::client::Client client(address, o.channel);
  std::filesystem::create_directories(o.out);
  const auto robot = tseasl::RobotModel::warthog();
  const auto started = std::chrono::steady_clock::now();

  std::vector<ProfileStats> stats;
  std::ofstream csv(std::filesystem::path(o.out) / "cycles.csv");
  tseasl::sim::writeCsvHeader(csv);
  for (const auto& profile : o.profiles) {
    std::vector<RunSummary> runs(static_cast<std::size_t>(o.worlds));
    std::atomic<int> next{0}, done{0}, cycles{0};
    std::mutex print;
    std::vector<std::thread> threads;
    for (int t = 0; t < o.parallel; ++t) {
      threads.emplace_back([&] {
        for (int w; (w = next++) < o.worlds;) {
          const std::uint64_t seed = o.first_seed + static_cast<std::uint64_t>(w);
          auto sc = tseasl::sim::forestScenario(seed, o.size, o.tree_cover, o.brush_max_cost, o.hills);
          tseasl::sim::World world(sc.world, o.range, {o.terrain_noise, seed});
          tseasl::sim::RunOptions ro;
          ro.profile = profile;
          ro.robot_id = "stab-w" + std::to_string(seed);
          ro.max_cycles = o.max_cycles;
          ro.max_expansions = o.max_expansions;
          auto r = tseasl::sim::runRobot(client, world, robot, sc.start, sc.goal, ro);
          cycles += r.cycles;
          const int d = ++done;
          {
            std::lock_guard lock(print);
            const double elapsed =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
            std::printf(
                "[%6.0f s] %-26s world %3d/%d (seed %llu): %s, %d cycles, %d interventions, %d "
                "recoveries; %d cycles so far\n",
                elapsed, profile.c_str(), d, o.worlds, static_cast<unsigned long long>(seed),
                r.outcome.c_str(), r.cycles, r.interventions, r.recoveries, cycles.load());
            std::fflush(stdout);
          }
          runs[static_cast<std::size_t>(w)] = std::move(r);
        }
      });
    }
    for (auto& t : threads) t.join();
    for (const auto& r : runs)
      for (const auto& rec : r.records) tseasl::sim::writeCsvRow(csv, rec);
    stats.push_back(summarise(profile, runs));
    if (stats.back().cycles < o.min_cycles) {
      std::printf("warning: %s has %d planning cycles, fewer than %d (add --worlds)\n", profile.c_str(),
                  stats.back().cycles, o.min_cycles);
    }
  }
  csv.close();

  const std::string md = table(stats);
  std::ofstream(std::filesystem::path(o.out) / "table.md") << md;
  nlohmann::json j = nlohmann::json::array();
  for (const auto& s : stats) {
    j.push_back({{"profile", s.profile},
                 {"runs", s.runs},
                 {"reached", s.reached},
                 {"cycles", s.cycles},
                 {"errors", s.errors},
                 {"mhd_defined", s.mhd_defined},
                 {"mhd_zero", s.mhd_zero},
                 {"mhd_above_0_2", s.mhd_above},
                 {"mhd_above_0_2_mean_m", s.mhd_above_mean},
                 {"mhd_mean_m", s.mhd_mean},
                 {"mhd_above_1m", s.mhd_above_1m},
                 {"mhd_above_0_2_prev_free", s.mhd_above_free},
                 {"mhd_above_0_2_prev_free_mean_m", s.mhd_above_free_mean},
                 {"mhd_above_0_2_prev_blocked", s.mhd_above_blocked},
                 {"mhd_above_0_2_prev_blocked_mean_m", s.mhd_above_blocked_mean},
                 {"side_change_defined", s.side_defined},
                 {"side_changes", s.side_changes},
                 {"side_changes_prev_free", s.side_changes_free},
                 {"interventions", s.interventions},
                 {"attitude_interventions", s.attitude_interventions},
                 {"max_roll_deg", s.max_roll_deg},
                 {"max_pitch_deg", s.max_pitch_deg},
                 {"distance_to_prev_p95", s.distance_to_prev_p95},
                 {"distance_to_prev_max", s.distance_to_prev_max},
                 {"near_misses", s.near_misses},
                 {"recoveries", s.recoveries},
                 {"distance_km", s.distance_km},
                 {"interventions_per_km", perKm(s.interventions, s.distance_km)},
                 {"near_misses_per_km", perKm(s.near_misses, s.distance_km)},
                 {"mean_time_to_goal_s", s.mean_time_to_goal},
                 {"mean_path_length_m", s.mean_path_length},
                 {"plan_ms_p50", s.plan_p50},
                 {"plan_ms_p95", s.plan_p95},
                 {"routes", s.routes}});
  }
  nlohmann::json doc = {
      {"worlds", o.worlds},         {"first_seed", o.first_seed},         {"size_m", o.size},
      {"tree_cover", o.tree_cover}, {"sensor_range_m", o.range},          {"terrain_noise", o.terrain_noise},
      {"hills", o.hills},           {"max_expansions", o.max_expansions}, {"profiles", j}};
  std::ofstream(std::filesystem::path(o.out) / "table.json") << doc.dump(2) << "\n";
  std::printf("\n%s\n", md.c_str());

  const std::string plot = std::string("/usr/bin/python3 ") + TSEASL_SOURCE_DIR +
                           "/bench/stability/plot_stability.py " +
                           (std::filesystem::path(o.out) / "cycles.csv").string() + " " + o.out;
  if (std::system(plot.c_str()) != 0) {
    std::fprintf(stderr, "tseasl_stability: the box plots failed (needs python3-matplotlib): %s\n",
                 plot.c_str());
    return 1;
  }
  // The paper's comparison: TSEASL at alpha 0.95 against the KEASL baseline.
  const auto find = [&](const std::string& p) -> const ProfileStats* {
    for (const auto& s : stats)
      if (s.profile == p) return &s;
    return nullptr;
  };
  if (const auto* b = find("keasl_baseline"), *t = find("tseasl_0.95"); b && t) {
    std::printf(
        "TSEASL 0.95 vs KEASL: MHD = 0 on %.0f%% of cycles (target >= 50%%); MHDs > 0.2 m %.2f x (<= 0.5); "
        "their mean %.2f x (<= 0.85); interventions %d vs %d (<=); time to goal %.3f x (<= 1.05); "
        "MHDs > 1 m %.2f x; mean MHD %.2f x\n",
        100.0 * t->mhd_zero / std::max(1, t->mhd_defined),
        static_cast<double>(t->mhd_above) / std::max(1, b->mhd_above),
        b->mhd_above_mean > 0 ? t->mhd_above_mean / b->mhd_above_mean : 0.0, t->interventions,
        b->interventions, b->mean_time_to_goal > 0 ? t->mean_time_to_goal / b->mean_time_to_goal : 0.0,
        static_cast<double>(t->mhd_above_1m) / std::max(1, b->mhd_above_1m),
        b->mhd_mean > 0 ? t->mhd_mean / b->mhd_mean : 0.0);
  }
  std::printf("wrote %s/{table.md, table.json, cycles.csv, mhd_all_log.png, mhd_above_0.2.png}\n",
              o.out.c_str());
  return 0;
}
