// Replicas behind nginx on this machine. (1) The balancer's cost: the same cycle (a 50 x 50 patch
// of a 500 x 500 map, the state, the request, the result) to one replica directly and through
// nginx, interleaved, so the difference of their transport overheads (round trip minus the
// server's cycle_ms) is what nginx adds per cycle. (2) Capacity: robots at 1 Hz with a 150 ms
// planning deadline, each on its own 500 x 500 forest, served by one replica directly or by two
// or three behind nginx, each replica with one planning thread; per configuration the most robots
// served with no cycle shed and p99 within 250 ms.
//
//   tseasl_fleet_bench --benchmark_out=fleet.json --benchmark_out_format=json
//   tseasl_fleet_bench --benchmark_filter=Capacity --load_seconds=20

#include "nginx_process.hpp"
#include "server_load.hpp"
#include "server_process.hpp"

#include <benchmark/benchmark.h>

namespace tseasl::bench {
namespace {

using namespace std::chrono_literals;

double g_load_seconds = 12.0;

/// `n` replicas with one planning thread each, on fixed free ports.
std::vector<std::unique_ptr<test::ServerProcess>> startReplicas(int n, std::vector<int>& ports) {
  std::vector<std::unique_ptr<test::ServerProcess>> replicas;
  for (int k = 0; k < n; ++k) {
    ports.push_back(test::freePort());
    replicas.push_back(std::make_unique<test::ServerProcess>(
        defaultConfig(), std::vector<std::string>{"--listen", "127.0.0.1:" + std::to_string(ports.back()),
                                                  "--planning-threads", "1", "--log-level", "warn"}));
  }
  return replicas;
}

void BM_BalancerOverhead(benchmark::State& state) {
  if (!test::NginxProcess::available()) {
    state.SkipWithError("nginx is not installed");
    return;
  }
  constexpr int kCycles = 100;
  const CostMap base = forest500(42);
  std::vector<int> ports;
  auto replicas = startReplicas(1, ports);
  test::NginxProcess nginx(test::scratchDir("fleet-bench-nginx"), ports);
  if (!replicas[0]->running() || !nginx.running()) {
    state.SkipWithError(("cannot start: " + replicas[0]->startError() + nginx.log()).c_str());
    return;
  }
  client::Client direct(replicas[0]->address());
  client::Client balanced(nginx.address());
  auto a = direct.navigate("direct", "default");
  auto b = balanced.navigate("balanced", "default");
  if (!sendWorld(*a, base).ok() || !sendWorld(*b, base).ok()) {
    state.SkipWithError("cannot send the world");
    return;
  }
  std::vector<double> overhead_direct, overhead_nginx, wall_direct, wall_nginx;
  for (auto _ : state) {
    for (int k = 0; k < kCycles; ++k) {
      const MapPatch patch = patchFor(base, k);
      for (auto* s : {a.get(), b.get()}) {
        const auto t0 = Clock::now();
        auto r = s->cycleWith(&patch, kStart);
        const double wall = ms(Clock::now() - t0);
        if (!r.ok()) {
          state.SkipWithError(r.status.toString().c_str());
          return;
        }
        (s == a.get() ? wall_direct : wall_nginx).push_back(wall);
        (s == a.get() ? overhead_direct : overhead_nginx).push_back(wall - r.result.cycle_ms());
      }
    }
  }
  state.counters["direct_overhead_ms_p50"] = percentile(overhead_direct, 0.5);
  state.counters["nginx_overhead_ms_p50"] = percentile(overhead_nginx, 0.5);
  state.counters["nginx_added_ms_p50"] = percentile(overhead_nginx, 0.5) - percentile(overhead_direct, 0.5);
  state.counters["nginx_added_ms_p90"] = percentile(overhead_nginx, 0.9) - percentile(overhead_direct, 0.9);
  state.counters["direct_round_trip_ms_p50"] = percentile(wall_direct, 0.5);
  state.counters["nginx_round_trip_ms_p50"] = percentile(wall_nginx, 0.5);
  state.counters["cycles"] = static_cast<double>(overhead_nginx.size());
}
BENCHMARK(BM_BalancerOverhead)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

/// Robots at 1 Hz, 150 ms deadline: `replicas` (0 = one replica, directly) and `robots`.
void BM_Capacity(benchmark::State& state) {
  const int replicas_n = static_cast<int>(state.range(0));
  const int robots = static_cast<int>(state.range(1));
  std::vector<int> ports;
  auto replicas = startReplicas(std::max(1, replicas_n), ports);
  for (const auto& r : replicas) {
    if (!r->running()) {
      state.SkipWithError(r->startError().c_str());
      return;
    }
  }
  std::unique_ptr<test::NginxProcess> nginx;
  std::string address = replicas[0]->address();
  if (replicas_n > 0) {
    nginx = std::make_unique<test::NginxProcess>(test::scratchDir("fleet-bench-lb"), ports);
    if (!nginx->running()) {
      state.SkipWithError(nginx->log().c_str());
      return;
    }
    address = nginx->address();
  }
  std::vector<CostMap> maps;
  for (int r = 0; r < robots; ++r) maps.push_back(forest500(1000 + static_cast<std::uint64_t>(r)));
  client::Client c(address);
  for (auto _ : state) {
    const LoadFigures f = driveRobots(c, maps, 150.0, g_load_seconds, "cap-");
    const double p99 = percentile(f.latencies, 0.99);
    state.counters["replicas"] = std::max(1, replicas_n);
    state.counters["via_nginx"] = replicas_n > 0 ? 1 : 0;
    state.counters["robots"] = robots;
    state.counters["latency_ms_p50"] = percentile(f.latencies, 0.5);
    state.counters["latency_ms_p99"] = p99;
    state.counters["failures"] = f.failures;
    state.counters["share_eps1"] =
        f.latencies.empty() ? 0.0 : static_cast<double>(f.optimal) / static_cast<double>(f.latencies.size());
    state.counters["served"] = f.failures == 0 && p99 <= 250.0 ? 1 : 0;
  }
}
BENCHMARK(BM_Capacity)
    ->ArgNames({"replicas", "robots"})
    ->ArgsProduct({{0, 2, 3}, {4, 8, 12, 16, 24, 32, 48}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace tseasl::bench

int main(int argc, char** argv) {
  return tseasl::bench::benchmarkMain(argc, argv, tseasl::bench::g_load_seconds);
}
