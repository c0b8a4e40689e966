// Planning on hills: KEASL (terrain-aware) against the plain state lattice with its slope cost
// (what a user of a 2D planner would do), and against the lattice without it, on 24 queries:
//  - 12 on windows of the two lidar tiles of ../shared/data/terrain (80 m x 80 m each, 6 per
//    tile), 12 on generated hills, ridges and gullies (generateTerrain, seeds 1-12), all with
//    seeded trees and brush;
//  - one query per world, 40-70 m, start and goal free and within the attitude limits.
// For each plan: found, duration, planning time, and every pose checked against the robot's
// attitude limits on the true ground (CollisionChecker::attitudeUseAt). The lattice's durations
// are given twice: as it planned them (its slope costs slow it down) and as its path takes when
// driven under the robot's real limits on that ground (re-timed by the terrain-aware evaluation,
// the fair comparison; only for paths within the limits). KEASL plans up to the robot's limits
// here (attitude_margin 1), so that both are held to the same ones.
//
//   tseasl_terrain_bench --benchmark_out=terrain.json --benchmark_out_format=json
// prints the table of the queries on stderr. TSEASL_TERRAIN_SET=N (default 0, the published set)
// draws another set of the same kind, other windows, forests and hills, to check that the figures
// are not particular to one set.

#include "bench_scenarios.hpp"

#include "tseasl/core/terrain.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace tseasl::bench {
namespace {

struct World {
  std::string name;
  std::shared_ptr<const CostMap> map;
  Query query;
};

/// Trees and brush on `size` x `size` metres.
CostMap forestOn(double size, std::uint64_t seed) {
  ForestOptions o;
  o.width_m = size;
  o.height_m = size;
  o.tree_cover = 0.04;
  o.brush_max_cost = 60;
  o.seed = seed;
  return generateForest(o);
}

/// The first of a seeded query set whose start and goal are within the attitude limits (at
/// their headings), or nullopt.
std::optional<Query> groundQuery(const std::shared_ptr<const CostMap>& map, std::uint64_t seed) {
  const RobotModel robot = RobotModel::warthog();
  const CollisionChecker truth(map, robot, UnknownCellPolicy{}, true);
  QueryRule rule;
  rule.min_distance_m = 40.0;
  rule.max_distance_m = 70.0;
  for (const Query& q : querySet(map, 12, seed, rule)) {
    // Some room on both: a use of at most 0.8.
    if (truth.attitudeUseAt(q.start) <= 0.8 && truth.attitudeUseAt(q.goal) <= 0.8) return q;
  }
  return std::nullopt;
}

/// TSEASL_TERRAIN_SET, or 0.
std::uint64_t querySetNumber() {
  const char* v = std::getenv("TSEASL_TERRAIN_SET");
  return v != nullptr ? std::strtoull(v, nullptr, 10) : 0;
}

const std::vector<World>& worlds() {
  static const std::vector<World> w = [] {
    std::vector<World> out;
    constexpr double kSize = 80.0;
    const std::uint64_t set = querySetNumber();
    // Another set: its windows shifted within the 200 m tiles (80 m windows at 0 .. 120 m), its
    // seeds apart from every other set's.
    const auto shifted = [&](double o) {
      return set == 0 ? o : std::fmod(o + 37.0 * static_cast<double>(set), 120.0);
    };
    std::uint64_t seed = 1 + 1000 * set;
    for (const char* tile : {"slovenia_hills", "minnesota_moraine"}) {
      for (const auto& [ox, oy] : std::vector<std::pair<double, double>>{
               {10, 10}, {110, 10}, {10, 110}, {110, 110}, {60, 60}, {60, 10}}) {
        // The window at the origin: the tile shifted under it.
        ElevationGrid ground =
            loadElevation(std::string(TSEASL_SHARED_DATA_DIR) + "/terrain/" + tile + ".yaml");
        const double wx = shifted(ox);
        const double wy = shifted(oy + 11.0 * static_cast<double>(set % 3));
        ground.info.origin_x -= wx;
        ground.info.origin_y -= wy;
        CostMap map = forestOn(kSize, seed);
        setElevationFrom(map, ground);
        auto shared = std::make_shared<const CostMap>(std::move(map));
        if (auto q = groundQuery(shared, seed)) {
          out.push_back({std::string(tile) + "@" + std::to_string(static_cast<int>(wx)) + "," +
                             std::to_string(static_cast<int>(wy)),
                         shared, *q});
        }
        ++seed;
      }
    }
    for (std::uint64_t n = 1; out.size() < 24 && n <= 40; ++n) {
      const std::uint64_t hills = n + 1000 * set;
      CostMap map = forestOn(kSize, 100 + hills);
      TerrainOptions t;
      t.seed = hills;
      setElevationFrom(map, generateTerrain(map.info(), t));
      auto shared = std::make_shared<const CostMap>(std::move(map));
      if (auto q = groundQuery(shared, 100 + hills))
        out.push_back({"hills-" + std::to_string(hills), shared, *q});
    }
    return out;
  }();
  return w;
}

struct Outcome {
  bool searched = false;  ///< the plan ran (the sloped lattice refuses starts on slopes it counts lethal)
  bool found = false;
  bool within_limits = false;  ///< every pose within the attitude limits on the true ground
  double planned_s = 0.0;      ///< the plan's own duration
  double ground_s = 0.0;       ///< its path driven under the real limits (+inf beyond them)
  double planning_ms = 0.0;
  double first_ms = 0.0;
  double max_roll_deg = 0.0;
  double max_pitch_deg = 0.0;
};

/// Each plan is timed this many times, each on a fresh copy of the map (planOnce: every one builds the map's
/// data, as the first plan on a new map does), the median kept: the machine is shared and noisy.
constexpr int kTimings = 3;

Outcome run(Planner& p, const World& w) {
  const RobotModel robot = RobotModel::warthog();
  Outcome o;
  plugin::PlanResult r;
  std::vector<double> planning_ms, first_ms;
  for (int t = 0; t < kTimings; ++t) {
    try {
      r = planOnce(p, w.map, w.query);
    } catch (const std::exception&) {
      // The sloped lattice refuses a start or goal on a slope it counts lethal: no plan.
      return o;
    }
    planning_ms.push_back(r.planning_ms);
    first_ms.push_back(r.first_solution_ms);
  }
  o.searched = true;
  o.found = r.found;
  o.planning_ms = median(planning_ms);
  o.first_ms = median(first_ms);
  if (!r.found) return o;
  const CollisionChecker truth(w.map, robot, UnknownCellPolicy{}, true);
  o.within_limits =
      std::all_of(r.trajectory.points.begin(), r.trajectory.points.end(),
                  [&](const TrajectoryPoint& q) { return truth.attitudeUseAt(q.pose()) <= 1.0; });
  o.planned_s = r.trajectory.duration();
  const PathEvaluation e = evaluatePath(r.trajectory, 0.0, truth);
  o.ground_s = e.feasible() ? e.duration : std::numeric_limits<double>::infinity();
  o.max_roll_deg = toDegrees(e.max_abs_roll);
  o.max_pitch_deg = toDegrees(e.max_abs_pitch);
  return o;
}

void BM_TerrainQueries(benchmark::State& state) {
  // Both planners judged against the same limits, the robot's: KEASL plans up to them here
  // (attitude_margin 1; the closed loop keeps the default margin for slip and tracking error).
  Planner keasl = loadPlanner("keasl", {{"attitude_margin", 1.0}});
  Planner lattice = loadPlanner("state_lattice");
  Planner flat = loadPlanner("state_lattice", {{"slope_cost", false}});
  Planner keasl2d = loadPlanner("keasl", {{"terrain_aware", false}, {"attitude_margin", 1.0}});
  for (auto _ : state) {
    int keasl_found = 0, keasl_beyond = 0, lattice_found = 0, lattice_beyond = 0, flat_found = 0,
        flat_beyond = 0, compared = 0, faster_ground = 0, faster_planned = 0, planned_pairs = 0;
    std::vector<double> ratio_ground, ratio_planned, keasl_ms, lattice_ms, keasl2d_ms, keasl_first_ms,
        lattice_first_ms, paired_keasl_ms, paired_lattice_ms, paired_ratio;
    std::fprintf(
        stderr,
        "| world | KEASL s | lattice s (planned) | lattice s (driven) | KEASL ms | lattice ms | KEASL "
        "max roll/pitch | lattice max roll/pitch | 2D lattice |\n|---|---|---|---|---|---|---|---|---|\n");
    for (const World& w : worlds()) {
      const Outcome k = run(keasl, w);
      const Outcome l = run(lattice, w);
      const Outcome f = run(flat, w);
      const Outcome k2 = run(keasl2d, w);
      keasl2d_ms.push_back(k2.planning_ms);
      keasl_found += k.found;
      keasl_beyond += k.found && !k.within_limits;
      lattice_found += l.found;
      lattice_beyond += l.found && !l.within_limits;
      flat_found += f.found;
      flat_beyond += f.found && !f.within_limits;
      keasl_ms.push_back(k.planning_ms);
      if (k.found) keasl_first_ms.push_back(k.first_ms);
      if (l.searched) lattice_ms.push_back(l.planning_ms);
      if (l.found) lattice_first_ms.push_back(l.first_ms);
      if (k.searched && l.searched) {
        paired_keasl_ms.push_back(k.planning_ms);
        paired_lattice_ms.push_back(l.planning_ms);
        paired_ratio.push_back(k.planning_ms / std::max(1e-9, l.planning_ms));
      }
      if (k.found && l.found) {
        ++planned_pairs;
        ratio_planned.push_back(k.planned_s / l.planned_s);
        faster_planned += k.planned_s < l.planned_s;
        if (std::isfinite(l.ground_s)) {
          ++compared;
          ratio_ground.push_back(k.planned_s / l.ground_s);
          faster_ground += k.planned_s < l.ground_s;
        }
      }
      const auto s = [](const Outcome& o, double v) {
        return o.found ? std::to_string(v).substr(0, 6) : "-";
      };
      std::fprintf(stderr, "| %s | %s | %s | %s | %.0f | %.0f | %.1f / %.1f%s | %.1f / %.1f%s | %s |\n",
                   w.name.c_str(), s(k, k.planned_s).c_str(), s(l, l.planned_s).c_str(),
                   std::isfinite(l.ground_s) ? s(l, l.ground_s).c_str() : "beyond", k.planning_ms,
                   l.planning_ms, k.max_roll_deg, k.max_pitch_deg, k.within_limits ? "" : " BEYOND",
                   l.max_roll_deg, l.max_pitch_deg, l.found ? (l.within_limits ? "" : " beyond") : " (none)",
                   f.found ? (f.within_limits ? "within" : "beyond") : "none");
    }
    const auto mean = [](const std::vector<double>& v) {
      double sum = 0.0;
      for (const double x : v) sum += x;
      return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
    };
    state.counters["queries"] = static_cast<double>(worlds().size());
    state.counters["keasl_found"] = keasl_found;
    state.counters["keasl_plans_beyond_limits"] = keasl_beyond;
    state.counters["lattice_found"] = lattice_found;
    state.counters["lattice_plans_beyond_limits"] = lattice_beyond;
    state.counters["lattice2d_found"] = flat_found;
    state.counters["lattice2d_plans_beyond_limits"] = flat_beyond;
    state.counters["compared_driven"] = compared;
    state.counters["mean_duration_ratio_driven"] = mean(ratio_ground);
    state.counters["share_keasl_faster_driven"] =
        compared > 0 ? static_cast<double>(faster_ground) / compared : 0;
    state.counters["compared_planned"] = planned_pairs;
    state.counters["mean_duration_ratio_planned"] = mean(ratio_planned);
    state.counters["share_keasl_faster_planned"] =
        planned_pairs > 0 ? static_cast<double>(faster_planned) / planned_pairs : 0;
    state.counters["keasl_median_planning_ms"] = median(keasl_ms);
    state.counters["lattice_median_planning_ms"] = median(lattice_ms);
    state.counters["planning_time_ratio"] = median(keasl_ms) / std::max(1e-9, median(lattice_ms));
    // The same on the queries both searched (the lattice refuses those whose start or goal its
    // slope cost calls lethal, often the hardest ones), and the median of the per-query ratios.
    state.counters["paired_queries"] = static_cast<double>(paired_ratio.size());
    state.counters["paired_keasl_median_planning_ms"] = median(paired_keasl_ms);
    state.counters["paired_lattice_median_planning_ms"] = median(paired_lattice_ms);
    state.counters["paired_planning_time_ratio"] =
        median(paired_keasl_ms) / std::max(1e-9, median(paired_lattice_ms));
    state.counters["median_per_query_planning_time_ratio"] = median(paired_ratio);
    state.counters["keasl_median_first_ms"] = median(keasl_first_ms);
    state.counters["lattice_median_first_ms"] = median(lattice_first_ms);
    // KEASL's own cost of knowing the ground: the same queries planned in 2D.
    state.counters["keasl2d_median_planning_ms"] = median(keasl2d_ms);
    state.counters["terrain_overhead_ratio"] = median(keasl_ms) / std::max(1e-9, median(keasl2d_ms));
  }
}
BENCHMARK(BM_TerrainQueries)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace tseasl::bench

BENCHMARK_MAIN();
