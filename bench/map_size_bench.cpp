// How a plan's cost grows with the map. Seeded forests of 100, 200 and 400 m (500 to 2000 cells a
// side at 0.2 m, 2000 being the server's default max_map_cells), on each a short query (25 m)
// and a long one (across the map, 80 to 380 m):
//  - offline: the plugins loaded from their .so files, each plan by a new context on a new copy
//    of the map (a new session's first plan), the median of three: time to the first solution,
//    the whole plan, the expansions; and the same query again on another copy (the next cycle's,
//    its heuristic kept);
//  - closed loop: tseasl-server (default config) and one tseasl-sim robot driving across a world
//    of that size, the median server cycle over the first cycles;
//  - the stability experiment's closed loop (its configuration and expansion cap, 100 m forests):
//    the median server cycle over whole runs;
//  - the memory one session costs on a 500 x 500 and a 2000 x 2000 map.
// With --baseline_bin=DIR the closed loop also runs another build's tseasl-server and tseasl-sim
// (e.g. the commit before a change) in the same run, interleaved, for a ratio on this noisy
// machine.
//
//   tseasl_map_size_bench --benchmark_out=map_size.json --benchmark_out_format=json
//   tseasl_map_size_bench --benchmark_filter=ClosedLoop --baseline_bin=../base/build/bin

#include "bench_scenarios.hpp"
#include "child_process.hpp"
#include "server_load.hpp"
#include "server_process.hpp"

#include <benchmark/benchmark.h>

#include <fstream>
#include <map>
#include <sstream>

namespace tseasl::bench {
namespace {

std::string g_baseline_bin;  // empty: no baseline
int g_closed_loop_cycles = 12;

constexpr double kShortQuery = 25.0;

/// A forest of `size` metres a side with both queries' ends clear: they run west to east along
/// the middle, from x = 10.
std::shared_ptr<const CostMap> forestOf(double size) {
  ForestOptions o;
  o.width_m = size;
  o.height_m = size;
  o.tree_cover = 0.06;
  o.seed = 7;
  o.keep_clear = {{10.0, size / 2, 3.0}, {10.0 + kShortQuery, size / 2, 3.0}, {size - 10.0, size / 2, 3.0}};
  return std::make_shared<const CostMap>(generateForest(o));
}

Query queryOf(double size, bool long_query) {
  const double y = size / 2;
  return {{10.0, y, 0.0}, {long_query ? size - 10.0 : 10.0 + kShortQuery, y, 0.0}};
}

Planner& planner(const std::string& type) {
  static std::map<std::string, Planner> planners;
  auto it = planners.find(type);
  if (it == planners.end()) it = planners.emplace(type, loadPlanner(type)).first;
  return it->second;
}

/// args: map side (m), long query (0/1), 0 state_lattice / 1 keasl.
void BM_Offline(benchmark::State& state) {
  const double size = static_cast<double>(state.range(0));
  const bool long_query = state.range(1) != 0;
  const std::string type = state.range(2) == 0 ? "state_lattice" : "keasl";
  const auto map = forestOf(size);
  const Query q = queryOf(size, long_query);
  Planner& p = planner(type);
  std::vector<double> first, whole, warm_first;
  plugin::PlanResult r;
  for (auto _ : state) {
    for (int k = 0; k < 3; ++k) {
      // A new session's first plan (planOnce: a new context)...
      r = planOnce(p, map, q);
      first.push_back(r.first_solution_ms);
      whole.push_back(r.planning_ms);
      // ...and its next cycle's: the same query on a new copy of the same map (its heuristic kept).
      plugin::PlanResult next;
      if (auto st = p.context->plan(
              {std::make_shared<const CostMap>(*map), {q.start, 0.0}, q.goal, false, {}}, {}, next);
          !st.ok())
        throw std::runtime_error(st.toString());
      warm_first.push_back(next.first_solution_ms);
    }
  }
  state.SetLabel(type + (long_query ? " long " : " short ") + std::to_string(static_cast<int>(size)) + " m");
  state.counters["found"] = r.found ? 1.0 : 0.0;
  state.counters["query_m"] = (q.goal.position() - q.start.position()).norm();
  state.counters["first_solution_ms"] = median(first);
  state.counters["planning_ms"] = median(whole);
  state.counters["next_cycle_first_solution_ms"] = median(warm_first);
  state.counters["final_eps"] = r.final_eps;
  state.counters["expansions"] = static_cast<double>(r.expansions);
}

/// The median server cycle (ms) and the cycles run of one tseasl-sim robot on a `size` m world,
/// server and sim from `bin`.
struct LoopFigures {
  double median_cycle_ms = 0.0;
  double median_plan_ms = 0.0;
  int cycles = 0;
};
/// How a closed-loop run is set up: the default configuration and its time budgets, or the
/// stability experiment's (searches cut at an expansion cap, as tseasl_stability runs them).
struct LoopSetup {
  std::filesystem::path config = defaultConfig();
  std::string profile = "default";
  std::uint64_t max_expansions = 0;  ///< 0: none
  int max_cycles = 0;                ///< 0: g_closed_loop_cycles
};

LoopFigures closedLoop(const std::filesystem::path& bin, double size, const LoopSetup& setup,
                       std::uint64_t seed = 3) {
  test::ServerProcess server(setup.config, {"--log-level", "warn"}, std::chrono::seconds(60),
                             bin / "tseasl-server");
  if (!server.running()) throw std::runtime_error(server.startError());
  const auto dir = test::scratchDir("map-size-bench");
  const auto csv = dir / "cycles.csv";
  const int cycles = setup.max_cycles > 0 ? setup.max_cycles : g_closed_loop_cycles;
  test::ChildProcess sim(
      {(bin / "tseasl-sim").string(), "--server", server.address(), "--profile", setup.profile, "--size",
       std::to_string(size), "--seed", std::to_string(seed), "--max-cycles", std::to_string(cycles),
       "--max-expansions", std::to_string(setup.max_expansions), "--csv", csv.string(), "--quiet"},
      {}, dir / "sim.log");
  if (!sim.wait(std::chrono::minutes(10))) throw std::runtime_error("tseasl-sim did not finish");
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  for (std::stringstream h(line); std::getline(h, line, ',');) header.push_back(line);
  const auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::runtime_error("cycles.csv has no column " + name);
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t cycle_col = column("cycle_ms");
  const std::size_t plan_col = column("plan_ms");
  std::vector<double> cycle_ms, plan_ms;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    for (std::stringstream row(line); std::getline(row, line, ',');) cells.push_back(line);
    if (cells.size() <= std::max(cycle_col, plan_col)) continue;
    cycle_ms.push_back(std::stod(cells[cycle_col]));
    plan_ms.push_back(std::stod(cells[plan_col]));
  }
  std::filesystem::remove_all(dir);
  return {median(cycle_ms), median(plan_ms), static_cast<int>(cycle_ms.size())};
}

/// args: world side (m); 0 the default profile (TSEASL over KEASL), 1 keasl_baseline (KEASL alone),
/// 2 regional (TSEASL over KEASL proven within 10 % of the optimum, its bound lowered by 0.1).
void BM_ClosedLoop(benchmark::State& state) {
  const double size = static_cast<double>(state.range(0));
  LoopSetup setup;
  setup.profile = state.range(1) == 0 ? "default" : state.range(1) == 1 ? "keasl_baseline" : "regional";
  LoopFigures now, base;
  try {
    for (auto _ : state) {
      if (!g_baseline_bin.empty()) base = closedLoop(g_baseline_bin, size, setup);
      now = closedLoop(TSEASL_BIN_DIR, size, setup);
    }
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  state.SetLabel(setup.profile + " " + std::to_string(static_cast<int>(size)) + " m world");
  state.counters["cycles"] = now.cycles;
  state.counters["median_cycle_ms"] = now.median_cycle_ms;
  state.counters["median_plan_ms"] = now.median_plan_ms;
  if (!g_baseline_bin.empty()) {
    state.counters["baseline_median_cycle_ms"] = base.median_cycle_ms;
    state.counters["cycle_ratio_to_baseline"] = now.median_cycle_ms / std::max(1e-9, base.median_cycle_ms);
  }
}

/// The stability experiment's closed loop (100 m forests, TSEASL 0.95 over KEASL, the
/// experiment's configuration and expansion cap), `worlds` runs to the goal: the median server
/// cycle over all their cycles, and with --baseline_bin the baseline's on the same worlds.
void BM_StabilityLoop(benchmark::State& state) {
  const int worlds = static_cast<int>(state.range(0));
  LoopSetup setup;
  setup.config = std::filesystem::path(TSEASL_SOURCE_DIR) / "bench/stability/experiment.yaml";
  setup.profile = "tseasl_0.95";
  setup.max_expansions = 150000;
  setup.max_cycles = 250;
  std::vector<double> now, base;
  int cycles = 0;
  try {
    for (auto _ : state) {
      for (int w = 1; w <= worlds; ++w) {
        // Interleaved: both builds see the machine in the same state.
        if (!g_baseline_bin.empty())
          base.push_back(closedLoop(g_baseline_bin, 100.0, setup, w).median_cycle_ms);
        const LoopFigures f = closedLoop(TSEASL_BIN_DIR, 100.0, setup, w);
        now.push_back(f.median_cycle_ms);
        cycles += f.cycles;
      }
    }
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  state.SetLabel("stability experiment, " + std::to_string(worlds) + " worlds");
  state.counters["cycles"] = cycles;
  state.counters["median_of_world_medians_ms"] = median(now);
  if (!g_baseline_bin.empty()) {
    state.counters["baseline_median_of_world_medians_ms"] = median(base);
    state.counters["ratio_to_baseline"] = median(now) / std::max(1e-9, median(base));
  }
}

/// What one session costs the server in memory on a map of `side` metres (arg, at 0.2 m), with
/// the goal across the map and 10 cycles (each with a patch and a move): the bytes its
/// planner says it keeps (SearchStats.context_bytes, the server's tseasl_session_bytes) and the
/// server's resident memory growth, which also holds the session's map and its copies.
void BM_SessionMemory(benchmark::State& state) {
  using namespace std::chrono_literals;
  const double side = static_cast<double>(state.range(0));
  ForestOptions o;
  o.width_m = side;
  o.height_m = side;
  o.tree_cover = 0.06;
  o.seed = 5;
  o.keep_clear = {{5.0, side / 2, 3.0}, {side - 5.0, side / 2, 3.0}};
  const CostMap map = generateForest(o);
  const auto server_process = startDefaultServer(state);
  if (!server_process) return;
  const test::ServerProcess& server = *server_process;
  const double rss_before = static_cast<double>(server.residentBytes());
  client::Client c(server.address());
  double context_bytes = 0.0, rss_peak = rss_before;
  for (auto _ : state) {
    auto s = c.navigate("memory", "default");
    RobotState robot{{5.0, side / 2, 0.0}, 0.0};
    if (auto st = s->sendMap(map); !st.ok()) {
      state.SkipWithError(("cannot send the map: " + st.toString()).c_str());
      return;
    }
    if (!s->sendState(robot).ok() || !s->sendGoal({side - 5.0, side / 2, 0.0}, 1).ok()) {
      state.SkipWithError("cannot send the state and goal");
      return;
    }
    for (int k = 0; k < 10; ++k) {
      if (!s->sendPatch(patchFor(map, k)).ok() || !s->sendState(robot).ok()) break;
      // The plugin's own budget: a first cycle with the goal 390 m away takes longer than 150 ms.
      auto out = s->cycle(client::CycleOptions{}, 60s);
      if (!out.ok()) {
        state.SkipWithError(("cycle failed: " + out.status.toString()).c_str());
        return;
      }
      context_bytes = std::max(context_bytes, static_cast<double>(out.result.search().context_bytes()));
      rss_peak = std::max(rss_peak, static_cast<double>(server.residentBytes()));
      const auto& t = out.result.selected();
      for (const auto& q : t.points()) {
        if (q.t() > 1.0) break;
        robot = {{q.x(), q.y(), q.yaw()}, q.v()};
      }
    }
    (void)s->close();
  }
  state.SetLabel(std::to_string(map.width()) + " x " + std::to_string(map.height()) + " cells");
  state.counters["planner_context_mb"] = context_bytes / 1e6;
  state.counters["server_rss_growth_mb"] = (rss_peak - rss_before) / 1e6;
}

void offlineArgs(benchmark::internal::Benchmark* b) {
  for (const int size : {100, 200, 400})
    for (const int long_query : {0, 1})
      for (const int type : {0, 1}) b->Args({size, long_query, type});
}
BENCHMARK(BM_Offline)->Apply(offlineArgs)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ClosedLoop)
    ->Args({100, 0})
    ->Args({200, 0})
    ->Args({400, 0})
    ->Args({400, 1})
    ->Args({200, 2})
    ->Args({400, 2})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StabilityLoop)->Arg(6)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SessionMemory)->Arg(100)->Arg(400)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace tseasl::bench

int main(int argc, char** argv) {
  return tseasl::bench::benchmarkMain(argc, argv, [](const std::string& a) {
    if (a.rfind("--baseline_bin=", 0) == 0) {
      tseasl::bench::g_baseline_bin = a.substr(15);
      return true;
    }
    if (a.rfind("--closed_loop_cycles=", 0) == 0) {
      tseasl::bench::g_closed_loop_cycles = std::stoi(a.substr(21));
      return true;
    }
    return false;
  });
}
