// The arbitration's costs. (1) Repair vs planning: on scenarios where a new tree blocks a KEASL
// trajectory halfway, the repair of that trajectory (the t_prev' optimizer) against a full KEASL
// plan on the same new map; the lateral lattice alone, then as the arbiter asks for it, with the
// new plan as the detour to join back when the lattice fails or loses to it at alpha 0.95. (2) The
// arbitration overhead without the repair (trim at the robot, re-time and collision-check on the map, MHD)
// for a trajectory of about 100 m.
//
//   tseasl_arbitration_bench --benchmark_out=arbitration.json --benchmark_out_format=json

#include "bench_scenarios.hpp"
#include "tseasl/core/mhd.hpp"
#include "tseasl/host/plugin_loader.hpp"

#include <benchmark/benchmark.h>

#include <thread>

namespace tseasl::bench {
namespace {

/// The map with a tree (a lethal disc) on the trajectory at `fraction` of its length.
std::shared_ptr<const CostMap> withTree(const CostMap& map, const Trajectory& t, double fraction,
                                        double radius) {
  CostMap out = map;
  const Vec2 c = t.interpolateAtArcLength(fraction * t.length()).position();
  const CellIndex lo = out.worldToCell(c.x() - radius, c.y() - radius);
  const CellIndex hi = out.worldToCell(c.x() + radius, c.y() + radius);
  for (int j = std::max(0, lo.j); j <= std::min(out.height() - 1, hi.j); ++j) {
    for (int i = std::max(0, lo.i); i <= std::min(out.width() - 1, hi.i); ++i) {
      if ((out.cellCenter(i, j) - c).norm() <= radius) out.set(i, j, cost::kLethal);
    }
  }
  return std::make_shared<const CostMap>(std::move(out));
}

void BM_RepairVersusPlan(benchmark::State& state) {
  Planner k = loadPlanner("keasl");
  struct Scenario {
    Query query;
    Trajectory previous;
    std::shared_ptr<const CostMap> map;
  };
  std::vector<Scenario> scenarios;
  for (const char* name : {"100by100_10", "100by100_15"}) {
    const auto base = nav2Forest(name);
    for (const auto& q : querySet(base, 12)) {
      plugin::PlanResult r;
      if (!k.context->plan({base, {q.start, 0.0}, q.goal, false, {}}, {}, r).ok() || !r.found) continue;
      scenarios.push_back({q, r.trajectory, withTree(*base, r.trajectory, 0.5, 0.5)});
    }
  }
  std::vector<double> plan_ms, repair_ms, duration_ratio, repair_expansions, with_detour_ms, join_ms;
  std::size_t repaired = 0, repaired_free = 0, blocked = 0, repaired_with_detour = 0, joined = 0,
              forced_joined = 0;
  for (auto _ : state) {
    plan_ms.clear();
    repair_ms.clear();
    with_detour_ms.clear();
    join_ms.clear();
    repaired_with_detour = joined = forced_joined = 0;
    repair_expansions.clear();
    duration_ratio.clear();
    repaired = repaired_free = blocked = 0;
    for (const auto& sc : scenarios) {
      auto map = std::make_shared<const CostMap>(*sc.map);  // a new map, as each cycle brings
      plugin::PlanResult plan;
      if (!k.context->plan({map, {sc.query.start, 0.0}, sc.query.goal, false, {}}, {}, plan).ok() ||
          !plan.found)
        continue;
      PathEvaluation before;
      (void)k.context->evaluate({map, sc.previous, 0.0}, before);
      if (before.collision_free) continue;  // the tree missed the footprint: not a repair scenario
      ++blocked;
      plugin::RepairRequest request;
      request.map = map;
      request.reference = sc.previous;
      plugin::PlanResult rep;
      if (!k.context->repair(request, {}, rep).ok()) continue;
      request.detour = plan.trajectory;
      request.detour_when_slower_than = plan.cost / 0.95;
      plugin::PlanResult with_detour;
      if (k.context->repair(request, {}, with_detour).ok() && with_detour.found) {
        ++repaired_with_detour;
        joined += with_detour.via_detour ? 1U : 0U;
        with_detour_ms.push_back(with_detour.planning_ms);
      }
      // The join itself, timed on every scenario: the lattice's repair never good enough.
      request.detour_when_slower_than = 0.0;
      plugin::PlanResult forced;
      if (k.context->repair(request, {}, forced).ok()) {
        forced_joined += forced.via_detour ? 1U : 0U;
        join_ms.push_back(forced.planning_ms - rep.planning_ms);
      }
      plan_ms.push_back(plan.planning_ms);
      repair_ms.push_back(rep.planning_ms);
      repair_expansions.push_back(static_cast<double>(rep.expansions));
      if (!rep.found) continue;
      ++repaired;
      PathEvaluation check;
      (void)k.context->evaluate({map, rep.trajectory, 0.0}, check);
      repaired_free += check.collision_free ? 1 : 0;
      duration_ratio.push_back(rep.cost / plan.cost);
    }
  }
  state.counters["scenarios"] = static_cast<double>(blocked);
  state.counters["repaired"] = static_cast<double>(repaired);
  state.counters["repaired_collision_free"] = static_cast<double>(repaired_free);
  state.counters["median_plan_ms"] = median(plan_ms);
  state.counters["median_repair_expansions"] = median(repair_expansions);
  state.counters["median_repair_ms"] = median(repair_ms);
  state.counters["repair_over_plan_time"] = median(repair_ms) / std::max(1e-9, median(plan_ms));
  state.counters["median_repaired_over_planned_duration"] = median(duration_ratio);
  state.counters["repaired_with_detour"] = static_cast<double>(repaired_with_detour);
  state.counters["joined_detour"] = static_cast<double>(joined);
  state.counters["median_repair_with_detour_ms"] = median(with_detour_ms);
  state.counters["forced_joined_cheaper"] = static_cast<double>(forced_joined);
  state.counters["median_join_ms"] = median(join_ms);
}
BENCHMARK(BM_RepairVersusPlan)->Unit(benchmark::kMillisecond)->Iterations(2);

/// Trim + re-time + collision check + MHD, without the repair, for a ~100 m trajectory.
void BM_ArbitrationOverhead(benchmark::State& state) {
  Planner k = loadPlanner("keasl");
  const auto map = nav2Forest("100by100_10");
  const Query q{{8.0, 8.0, 0.78}, {80.0, 80.0, 0.78}};
  plugin::PlanResult r;
  if (!k.context->plan({map, {q.start, 0.0}, q.goal, false, {}}, {}, r).ok() || !r.found) {
    state.SkipWithError("no trajectory to arbitrate");
    return;
  }
  const Trajectory& previous = r.trajectory;
  const auto robot = previous.interpolateAtArcLength(3.0);
  std::vector<double> us;
  for (auto _ : state) {
    const auto t0 = SteadyClock::now();
    const auto proj = previous.project(robot.pose(), 0);
    const Trajectory trimmed = previous.trimmedAt(proj);
    PathEvaluation updated;
    (void)k.context->evaluate({map, trimmed, robot.v}, updated);
    const double mhd = directedMhd(updated.trajectory, previous);
    benchmark::DoNotOptimize(mhd);
    us.push_back(std::chrono::duration<double, std::micro>(SteadyClock::now() - t0).count());
  }
  state.counters["trajectory_m"] = previous.length();
  state.counters["median_overhead_ms"] = median(us) / 1000.0;
}
BENCHMARK(BM_ArbitrationOverhead)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace tseasl::bench

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::AddCustomContext("maps", "100by100_10 and 100by100_15 at 0.2 m, Warthog, KEASL defaults");
  benchmark::AddCustomContext("hardware_concurrency", std::to_string(std::thread::hardware_concurrency()));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
