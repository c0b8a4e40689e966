// Skid-steer motions (turns in place, reverse) in both lattices.
//  - BM_OpenQueries: what they cost on the existing open queries (the lattice benchmarks' 24, on
//    100by100_10 and 100by100_15 at 0.2 m, 60-120 m, start facing the goal): time to the first
//    and the final solution with both options on, as a ratio to the same lattice with both off,
//    measured in the same run (the two settings interleaved query by query, each query planned
//    `kRepeats` times per setting and its median kept, so the ratio is robust to a noisy machine).
//  - BM_BoxedIn: the tests' 25 boxed-in queries (tests/support/skid_steer_queries.hpp) with and
//    without them: how many are solved, and what the solutions drive.
//
//   tseasl_skid_steer_bench --benchmark_out=skid_steer.json --benchmark_out_format=json

#include "bench_scenarios.hpp"
#include "skid_steer_queries.hpp"

#include <benchmark/benchmark.h>

#include <thread>

namespace tseasl::bench {
namespace {

constexpr int kRepeats = 3;

struct OpenScenario {
  std::shared_ptr<const CostMap> map;
  std::vector<Query> queries;
};
const std::vector<OpenScenario>& openQueries() {
  static const std::vector<OpenScenario> s = [] {
    std::vector<OpenScenario> out;
    for (const char* name : {"100by100_10", "100by100_15"}) {
      auto map = nav2Forest(name);
      out.push_back({map, querySet(map, 12)});
    }
    return out;
  }();
  return s;
}

struct Timing {
  double first_ms = 0.0;
  double final_ms = 0.0;
  double cost = 0.0;
  bool found = false;
};

/// The median-time plan of `kRepeats` (each on a new copy of the map, as the server plans).
Timing timed(Planner& p, const std::shared_ptr<const CostMap>& map, const Query& q) {
  std::vector<double> first, final;
  Timing out;
  for (int k = 0; k < kRepeats; ++k) {
    const plugin::PlanResult r = planOnce(p, map, q);
    first.push_back(r.first_solution_ms);
    final.push_back(r.planning_ms);
    out.found = r.found;
    out.cost = r.cost;
  }
  out.first_ms = median(first);
  out.final_ms = median(final);
  return out;
}

void BM_OpenQueries(benchmark::State& state, const std::string& type) {
  Planner off = loadPlanner(type, {}, RobotModel::warthog().forwardOnly());
  Planner on = loadPlanner(type, {}, RobotModel::warthog());
  std::vector<double> off_first, on_first, off_final, on_final, cost_ratio;
  int both = 0, turned = 0, reversed = 0;
  for (auto _ : state) {
    off_first.clear();
    on_first.clear();
    off_final.clear();
    on_final.clear();
    cost_ratio.clear();
    both = turned = reversed = 0;
    for (const auto& sc : openQueries()) {
      for (const auto& q : sc.queries) {
        const Timing a = timed(off, sc.map, q);
        const Timing b = timed(on, sc.map, q);
        if (!a.found || !b.found) continue;
        ++both;
        off_first.push_back(a.first_ms);
        on_first.push_back(b.first_ms);
        off_final.push_back(a.final_ms);
        on_final.push_back(b.final_ms);
        cost_ratio.push_back(b.cost / a.cost);
        const plugin::PlanResult r = planOnce(on, sc.map, q);
        turned += r.trajectory.turnsInPlace() > 0 ? 1 : 0;
        reversed += r.trajectory.reverseLength() > 0.0 ? 1 : 0;
      }
    }
  }
  double mean_cost_ratio = 0.0;
  for (const double c : cost_ratio) mean_cost_ratio += c / static_cast<double>(cost_ratio.size());
  state.counters["queries_both_found"] = both;
  state.counters["off_median_first_ms"] = median(off_first);
  state.counters["on_median_first_ms"] = median(on_first);
  state.counters["first_ratio"] = median(on_first) / median(off_first);
  state.counters["off_median_final_ms"] = median(off_final);
  state.counters["on_median_final_ms"] = median(on_final);
  state.counters["final_ratio"] = median(on_final) / median(off_final);
  state.counters["mean_cost_ratio_on_off"] = mean_cost_ratio;
  state.counters["plans_that_turn_in_place"] = turned;
  state.counters["plans_that_reverse"] = reversed;
}
BENCHMARK_CAPTURE(BM_OpenQueries, state_lattice, std::string("state_lattice"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_OpenQueries, keasl, std::string("keasl"))->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_BoxedIn(benchmark::State& state, const std::string& type) {
  static const auto queries = test::skidSteerQueries(TSEASL_SHARED_DATA_DIR);
  Planner off = loadPlanner(type, {}, RobotModel::warthog().forwardOnly());
  Planner on = loadPlanner(type, {}, RobotModel::warthog());
  int solved_on = 0, solved_off = 0, must_fail = 0, forward_no_path = 0, turns = 0;
  double reverse_m = 0.0;
  std::vector<double> first, final;
  for (auto _ : state) {
    solved_on = solved_off = must_fail = forward_no_path = turns = 0;
    reverse_m = 0.0;
    first.clear();
    final.clear();
    for (const auto& q : queries) {
      const Query query{q.start, q.goal};
      const plugin::PlanResult a = planOnce(off, q.map, query);
      const plugin::PlanResult b = planOnce(on, q.map, query);
      solved_off += a.found ? 1 : 0;
      if (q.forward_must_fail) {
        ++must_fail;
        forward_no_path += a.no_path ? 1 : 0;
      }
      if (!b.found) continue;
      ++solved_on;
      first.push_back(b.first_solution_ms);
      final.push_back(b.planning_ms);
      reverse_m += b.trajectory.reverseLength();
      turns += b.trajectory.turnsInPlace();
    }
  }
  state.counters["queries"] = static_cast<double>(queries.size());
  state.counters["solved_with_skid_steer"] = solved_on;
  state.counters["solved_forward_only"] = solved_off;
  state.counters["forward_must_fail"] = must_fail;
  state.counters["forward_only_no_path"] = forward_no_path;
  state.counters["median_first_ms"] = median(first);
  state.counters["median_final_ms"] = median(final);
  state.counters["reverse_m_total"] = reverse_m;
  state.counters["turns_in_place_total"] = turns;
}
BENCHMARK_CAPTURE(BM_BoxedIn, state_lattice, std::string("state_lattice"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_BoxedIn, keasl, std::string("keasl"))->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace tseasl::bench

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::AddCustomContext("maps", "100by100_10 and 100by100_15 at 0.2 m; seeded forests; Warthog");
  benchmark::AddCustomContext("hardware_concurrency", std::to_string(std::thread::hardware_concurrency()));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
