// Lattice planning micro benchmarks: the heuristic's Dijkstra, control-set generation, swath
// checks, and planning with the state-lattice plugin (loaded from its .so) over a fixed query set
// on 100by100_10 at 0.2 m (500 x 500 cells) with the Warthog.
//
//   tseasl_lattice_bench --benchmark_out=lattice.json --benchmark_out_format=json

#include "bench_scenarios.hpp"
#include "tseasl/core/lattice_search.hpp"
#include "tseasl/core/spiral.hpp"
#include "tseasl/host/plugin_loader.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <thread>

namespace tseasl::bench {
namespace {

constexpr std::size_t kQueries = 12;

const std::shared_ptr<const CostMap>& forest() {
  static const auto map = nav2Forest("100by100_10");
  return map;
}
const std::vector<Query>& queries() {
  static const auto q = querySet(forest(), kQueries);
  return q;
}

void BM_ControlSetGeneration(benchmark::State& state) {
  ControlSetOptions o;
  std::size_t n = 0;
  for (auto _ : state) {
    const ControlSet cs = ControlSet::generate(o);
    n = cs.size();
    benchmark::DoNotOptimize(n);
  }
  state.counters["primitives"] = static_cast<double>(n);
}
BENCHMARK(BM_ControlSetGeneration)->Unit(benchmark::kMillisecond);

void BM_MotionTableBuild(benchmark::State& state) {
  const ControlSet cs = ControlSet::generate({});
  std::size_t cells = 0;
  for (auto _ : state) {
    const MotionTable t(cs, RobotModel::warthog(), 0.2);
    cells = t.swathCellCount();
    benchmark::DoNotOptimize(cells);
  }
  state.counters["swath_cells"] = static_cast<double>(cells);
}
BENCHMARK(BM_MotionTableBuild)->Unit(benchmark::kMillisecond);

/// Solving cubic spirals as KEASL's exact start does every plan (its online edges): from a pose
/// off the lattice to the end of every primitive of the nearest heading.
void BM_SolveSpiral(benchmark::State& state) {
  const ControlSet cs = ControlSet::generate({});
  std::vector<Pose2> ends;
  for (const auto& p : cs.forHeading(0)) {
    if (p.direction == Direction::kForward)
      ends.push_back(p.sample(32, cs.options().lattice_spacing).back().pose);
  }
  std::size_t solved = 0;
  std::size_t k = 0;
  for (auto _ : state) {
    // A start up to a few centimetres and degrees off the lattice point, different each time.
    const double t = 0.37 * static_cast<double>(k++);
    const double dx = 0.1 * std::sin(t), dy = 0.1 * std::cos(1.3 * t), dyaw = 0.05 * std::sin(0.7 * t);
    for (const Pose2& e : ends) {
      const auto sp = solveSpiral(e.x - dx, e.y - dy, e.yaw - dyaw);
      solved += sp ? 1 : 0;
      benchmark::DoNotOptimize(sp);
    }
  }
  state.counters["spirals_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * ends.size()), benchmark::Counter::kIsRate);
  state.counters["solved_share"] = static_cast<double>(solved) / static_cast<double>(std::max<std::size_t>(
                                                                     1, state.iterations() * ends.size()));
}
BENCHMARK(BM_SolveSpiral)->Unit(benchmark::kMicrosecond);

/// The heuristic's own Dijkstra over the whole 500 x 500 grid (setup + full expansion).
void BM_HeuristicFullDijkstra(benchmark::State& state) {
  const ControlSet cs = ControlSet::generate({});
  const MotionTable table(cs, RobotModel::warthog(), 0.2);
  const LatticeMapData data(forest(), RobotModel::warthog(), UnknownCellPolicy{});
  TimeHeuristic h;
  std::size_t k = 0;
  for (auto _ : state) {
    h.reset(data, queries()[k++ % queries().size()].goal.position(), 1.0, kOctileAdmissibleScale);
    h.expandAll();
  }
  state.counters["cells_expanded"] = static_cast<double>(h.expansions());
}
BENCHMARK(BM_HeuristicFullDijkstra)->Unit(benchmark::kMillisecond);

/// One edge evaluation (duration + collision by distance field and swath) from random lattice
/// points of the forest, all motions of a heading.
void BM_SwathCheck(benchmark::State& state) {
  const ControlSet cs = ControlSet::generate({});
  const MotionTable table(cs, RobotModel::warthog(), 0.2);
  const LatticeMapData data(forest(), RobotModel::warthog(), UnknownCellPolicy{});
  SeededRandom rng(5);
  std::vector<std::array<int, 3>> starts;
  for (int k = 0; k < 4096; ++k) {
    starts.push_back({static_cast<int>(20 + rng.next() % 460), static_cast<int>(20 + rng.next() % 460),
                      static_cast<int>(rng.next() % 16)});
  }
  std::size_t edges = 0;
  std::size_t blocked = 0;
  std::size_t idx = 0;
  for (auto _ : state) {
    const auto& [i, j, k] = starts[idx++ % starts.size()];
    const auto& motions = table.forHeading(k);
    for (std::size_t m = 0; m < motions.size(); ++m) {
      const double c = data.motionCost(motions[m], i, j);
      blocked += std::isinf(c) ? 1 : 0;
      benchmark::DoNotOptimize(c);
      ++edges;
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(edges));
  state.counters["blocked_fraction"] =
      static_cast<double>(blocked) / static_cast<double>(std::max<std::size_t>(1, edges));
}
BENCHMARK(BM_SwathCheck);

/// All queries per iteration; the counters are medians over the query set.
void BM_LatticePlanQuerySet(benchmark::State& state, const std::string& type) {
  Planner p = loadPlanner(type);
  std::vector<double> first;
  std::vector<double> final_ms;
  std::vector<double> ratio;
  std::vector<double> duration;
  std::vector<double> expansions;
  std::size_t eps1 = 0;
  std::size_t found = 0;
  // The heuristic's own full Dijkstra per query, for the first-solution ratio.
  const ControlSet cs = ControlSet::generate({});
  const MotionTable table(cs, RobotModel::warthog(), 0.2);
  const LatticeMapData data(forest(), RobotModel::warthog(), UnknownCellPolicy{});
  std::vector<double> dijkstra_ms;
  TimeHeuristic h;
  for (const auto& q : queries()) {
    const auto t0 = SteadyClock::now();
    h.reset(data, q.goal.position(), 1.0, kOctileAdmissibleScale);
    h.expandAll();
    dijkstra_ms.push_back(std::chrono::duration<double, std::milli>(SteadyClock::now() - t0).count());
  }
  for (auto _ : state) {
    first.clear();
    final_ms.clear();
    ratio.clear();
    duration.clear();
    expansions.clear();
    eps1 = found = 0;
    for (std::size_t k = 0; k < queries().size(); ++k) {
      const auto r = planOnce(p, forest(), queries()[k]);
      if (!r.found) continue;
      ++found;
      first.push_back(r.first_solution_ms);
      final_ms.push_back(r.planning_ms);
      ratio.push_back(r.first_solution_ms / dijkstra_ms[k]);
      duration.push_back(r.cost);
      expansions.push_back(static_cast<double>(r.expansions));
      eps1 += r.final_eps == 1.0 ? 1 : 0;
    }
  }
  state.counters["queries"] = static_cast<double>(queries().size());
  state.counters["found"] = static_cast<double>(found);
  state.counters["reached_eps1"] = static_cast<double>(eps1);
  state.counters["median_first_solution_ms"] = median(first);
  state.counters["median_final_solution_ms"] = median(final_ms);
  state.counters["median_heuristic_dijkstra_ms"] = median(dijkstra_ms);
  state.counters["median_first_over_dijkstra"] = median(ratio);
  state.counters["max_first_over_dijkstra"] =
      ratio.empty() ? 0.0 : *std::max_element(ratio.begin(), ratio.end());
  state.counters["median_duration_s"] = median(duration);
  state.counters["median_expansions"] = median(expansions);
}
BENCHMARK_CAPTURE(BM_LatticePlanQuerySet, state_lattice, std::string("state_lattice"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

}  // namespace
}  // namespace tseasl::bench

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::AddCustomContext("map", "100by100_10 at 0.2 m (500 x 500), Warthog footprint");
  benchmark::AddCustomContext("hardware_concurrency", std::to_string(std::thread::hardware_concurrency()));
  const auto& q = tseasl::bench::queries();
  std::string list;
  for (const auto& x : q) {
    list += "(" + std::to_string(x.start.x).substr(0, 5) + "," + std::to_string(x.start.y).substr(0, 5) +
            ")->(" + std::to_string(x.goal.x).substr(0, 5) + "," + std::to_string(x.goal.y).substr(0, 5) +
            ") ";
  }
  benchmark::AddCustomContext("queries", list);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
