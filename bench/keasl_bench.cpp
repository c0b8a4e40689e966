// KEASL beside the plain state lattice on the lattice query set (100by100_10 and 100by100_15 at
// 0.2 m, Warthog), both re-timed by the same full velocity profile, also with a brush layer and
// on shorter queries that begin with a turn; and the edge library's size and build time.
//
//   tseasl_keasl_bench --benchmark_out=keasl.json --benchmark_out_format=json

#include "bench_scenarios.hpp"
#include "edge_library.hpp"
#include "tseasl/host/plugin_loader.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <iostream>
#include <thread>

namespace tseasl::bench {
namespace {

constexpr std::size_t kQueriesPerMap = 12;

struct Scenario {
  std::string map_name;
  std::shared_ptr<const CostMap> map;
  std::vector<Query> queries;
};
const std::vector<Scenario>& scenarios() {
  static const std::vector<Scenario> s = [] {
    std::vector<Scenario> out;
    for (const char* name : {"100by100_10", "100by100_15"}) {
      auto map = nav2Forest(name);
      out.push_back({name, map, querySet(map, kQueriesPerMap)});
    }
    // The same maps and queries with a brush layer of traversal cost (terrain-aware variant).
    for (std::size_t k = 0; k < 2; ++k) {
      out.push_back({out[k].map_name + "+brush", withBrush(*out[k].map, 180), out[k].queries});
    }
    // Not the issue's set: 20-40 m with the start heading at random, so plans begin with a turn.
    for (std::size_t k = 0; k < 2; ++k) {
      out.push_back({out[k].map_name + "+turning", out[k].map,
                     querySet(out[k].map, kQueriesPerMap, 2025, {20.0, 40.0, false})});
    }
    return out;
  }();
  return s;
}

enum class QueryKind { kIssueSet, kBrush, kTurning };
const char* suffixOf(QueryKind kind) {
  return kind == QueryKind::kBrush ? "+brush" : kind == QueryKind::kTurning ? "+turning" : "";
}

void BM_KeaslVersusLattice(benchmark::State& state, const plugin::ParameterMap& keasl_params,
                           QueryKind kind) {
  Planner lattice = loadPlanner("state_lattice");
  Planner keasl = loadPlanner("keasl", keasl_params);
  std::vector<double> gain;  // 1 - keasl / lattice duration
  // Duration over the rest-to-rest straight-line bound: what any planner could still gain.
  std::vector<double> lattice_excess, keasl_excess;
  const RobotModel robot = RobotModel::warthog();
  const double goal_tolerance = 1.0;  // both planners' default
  std::vector<double> k_first, k_final, l_first, l_final;
  std::size_t both = 0, keasl_lower = 0, lattice_only = 0, keasl_only = 0;
  for (auto _ : state) {
    gain.clear();
    lattice_excess.clear();
    keasl_excess.clear();
    k_first.clear();
    k_final.clear();
    l_first.clear();
    l_final.clear();
    both = keasl_lower = lattice_only = keasl_only = 0;
    for (const auto& sc : scenarios()) {
      const std::string suffix = suffixOf(kind);
      const bool plain_map = sc.map_name.find('+') == std::string::npos;
      if (suffix.empty() ? !plain_map : sc.map_name.find(suffix) == std::string::npos) continue;
      for (const auto& q : sc.queries) {
        const auto l = planOnce(lattice, sc.map, q);
        const auto k = planOnce(keasl, sc.map, q);
        if (l.found) {
          l_first.push_back(l.first_solution_ms);
          l_final.push_back(l.planning_ms);
        }
        if (k.found) {
          k_first.push_back(k.first_solution_ms);
          k_final.push_back(k.planning_ms);
        }
        if (l.found && k.found) {
          ++both;
          gain.push_back(1.0 - k.cost / l.cost);
          const double bound = restToRestLowerBound(robot, q, goal_tolerance);
          lattice_excess.push_back(l.cost / bound - 1.0);
          keasl_excess.push_back(k.cost / bound - 1.0);
          keasl_lower += k.cost < l.cost ? 1 : 0;
        } else if (l.found) {
          ++lattice_only;
        } else if (k.found) {
          ++keasl_only;
        }
      }
    }
  }
  auto mean = [](const std::vector<double>& v) {
    double sum = 0.0;
    for (const double x : v) sum += x;
    return sum / static_cast<double>(std::max<std::size_t>(1, v.size()));
  };
  const double mean_gain = mean(gain);
  state.counters["lattice_mean_excess_over_bound"] = mean(lattice_excess);
  state.counters["keasl_mean_excess_over_bound"] = mean(keasl_excess);
  state.counters["queries_both_found"] = static_cast<double>(both);
  state.counters["lattice_only_found"] = static_cast<double>(lattice_only);
  state.counters["keasl_only_found"] = static_cast<double>(keasl_only);
  state.counters["keasl_lower_share"] =
      static_cast<double>(keasl_lower) / static_cast<double>(std::max<std::size_t>(1, both));
  state.counters["mean_duration_reduction"] = mean_gain;
  state.counters["keasl_median_first_ms"] = median(k_first);
  state.counters["keasl_median_final_ms"] = median(k_final);
  state.counters["lattice_median_first_ms"] = median(l_first);
  state.counters["lattice_median_final_ms"] = median(l_final);
  state.counters["final_time_ratio"] = median(k_final) / std::max(1e-9, median(l_final));
}
// The default configuration, and other adaptation sets for comparison (lateral x longitudinal
// offsets in map cells).
using Params = plugin::ParameterMap;
BENCHMARK_CAPTURE(BM_KeaslVersusLattice, default, Params{}, QueryKind::kIssueSet)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);
BENCHMARK_CAPTURE(BM_KeaslVersusLattice, default_with_brush, Params{}, QueryKind::kBrush)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_KeaslVersusLattice, default_turning_queries, Params{}, QueryKind::kTurning)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_KeaslVersusLattice, no_reopen, Params{{"reopen_at_final", false}}, QueryKind::kIssueSet)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_KeaslVersusLattice, lat5_step1,
                  Params{{"lateral_offsets", std::vector<double>{-2, -1, 0, 1, 2}}}, QueryKind::kIssueSet)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_KeaslVersusLattice, lat3_lon3,
                  Params{{"lateral_offsets", std::vector<double>{-2, 0, 2}},
                         {"longitudinal_offsets", std::vector<double>{-2, 0, 2}}},
                  QueryKind::kIssueSet)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_KeaslVersusLattice, lat3_step1,
                  Params{{"lateral_offsets", std::vector<double>{-1, 0, 1}}}, QueryKind::kIssueSet)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_KeaslVersusLattice, lat5_step2,
                  Params{{"lateral_offsets", std::vector<double>{-4, -2, 0, 2, 4}}}, QueryKind::kIssueSet)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

/// The edge library alone, with the default adaptations, at 0.2 m.
void BM_EdgeLibraryBuild(benchmark::State& state) {
  const ControlSet controls = ControlSet::generate({});
  const keasl::AdaptationSet adaptations({-2, 0, 2}, {0});
  std::size_t edges = 0, feasible = 0, swath = 0;
  for (auto _ : state) {
    const keasl::EdgeLibrary lib(controls, adaptations, RobotModel::warthog(), 0.2);
    edges = lib.edgeCount();
    feasible = lib.feasibleCount();
    swath = lib.swathCellCount();
  }
  state.counters["edges"] = static_cast<double>(edges);
  state.counters["feasible_edges"] = static_cast<double>(feasible);
  state.counters["swath_cells"] = static_cast<double>(swath);
  state.counters["approx_MB"] =
      static_cast<double>(swath * sizeof(CellIndex) + feasible * 40 * sizeof(Motion::Sample)) / 1e6;
}
BENCHMARK(BM_EdgeLibraryBuild)->Unit(benchmark::kMillisecond)->Iterations(3);

/// What KEASL's search does per edge on hills, without the search: every library edge (default
/// adaptations, 0.2 m) from a fixed sample of cells of an 80 m forest on generated hills, timed
/// with its pose-by-pose attitude (timeMotion with the TerrainView), as the search times them.
void BM_TimeEdgesOnHills(benchmark::State& state) {
  const ControlSet controls = ControlSet::generate({});
  const keasl::AdaptationSet adaptations({-2, 0, 2}, {0});
  const RobotModel robot = RobotModel::warthog();
  const keasl::EdgeLibrary lib(controls, adaptations, robot, 0.2);
  ForestOptions fo;
  fo.width_m = fo.height_m = 80.0;
  fo.tree_cover = 0.0;
  fo.seed = 7;
  CostMap ground = generateForest(fo);
  TerrainOptions t;
  t.seed = 3;
  setElevationFrom(ground, generateTerrain(ground.info(), t));
  auto map = std::make_shared<const CostMap>(std::move(ground));
  const LatticeMapData data(map, robot, UnknownCellPolicy{}, true);
  const keasl::TerrainView view(*map, robot, true);
  keasl::TimingScratch scratch;
  const int w = map->width();
  std::size_t timed = 0, feasible = 0;
  for (auto _ : state) {
    timed = feasible = 0;
    for (int cj = 60; cj < map->height() - 60; cj += 23) {
      for (int ci = 60; ci < w - 60; ci += 23) {
        const std::uint8_t* cells = map->cells().data() + map->index(ci, cj);
        for (int k = 0; k < kNumHeadings; ++k) {
          for (std::size_t p = 0; p < controls.forHeading(k).size(); ++p) {
            for (int a = 0; a < adaptations.size(); ++a) {
              for (int b = 0; b < adaptations.size(); ++b) {
                const keasl::AdaptedEdge& e = lib.edge(k, p, a, b);
                if (!e.feasible || e.motion.direction == Direction::kTurnInPlace) continue;
                const keasl::EdgeGround on{&view, &e.contacts, ci, cj};
                const keasl::Timing timing =
                    keasl::timeMotion(e.motion, cells, w, data, 1.0F, static_cast<float>(robot.max_accel),
                                      static_cast<float>(robot.max_decel), scratch, &on);
                ++timed;
                feasible += std::isfinite(timing.duration) ? 1 : 0;
                benchmark::DoNotOptimize(timing);
              }
            }
          }
        }
      }
    }
  }
  state.counters["edges_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * timed), benchmark::Counter::kIsRate);
  state.counters["feasible_share"] =
      static_cast<double>(feasible) / static_cast<double>(std::max<std::size_t>(1, timed));
}
BENCHMARK(BM_TimeEdgesOnHills)->Unit(benchmark::kMillisecond);

void BM_KeaslConfigure(benchmark::State& state) {
  double ms = 0.0;
  for (auto _ : state) {
    Planner p = loadPlanner("keasl");
    ms = p.configure_ms;
  }
  state.counters["configure_ms"] = ms;
}
BENCHMARK(BM_KeaslConfigure)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace tseasl::bench

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::AddCustomContext(
      "maps", "100by100_10 and 100by100_15 at 0.2 m (500 x 500), Warthog footprint and limits");
  benchmark::AddCustomContext("hardware_concurrency", std::to_string(std::thread::hardware_concurrency()));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
