// A good robot's cycle latency on a quiet server and during each attack of tests/support/attacks.hpp
// (same server, same run), and the server's memory. One server with TLS and identities; the
// robot plans on a 500 x 500 forest at 2 Hz, a 50 x 50 patch and its state with each request.
//
//   tseasl_abuse_bench --benchmark_out=bench/results/abuse.json --benchmark_out_format=json
//   tseasl_abuse_bench --cycles=60        # cycles per phase (default 30)
//
// Counters per phase: <phase>_p50_ms, <phase>_p99_ms, <phase>_p99_ratio (to the quiet phase's
// p99), <phase>_rss_peak_mb (the server's VmRSS, sampled every 50 ms), <phase>_attack_calls.

#include "attacks.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstring>
#include <functional>

namespace tseasl::bench {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

int g_cycles = 30;

CostMap forest500() {
  ForestOptions o;
  o.width_m = 100.0;
  o.height_m = 100.0;
  o.resolution = 0.2;
  o.tree_cover = 0.06;
  o.seed = 42;
  o.keep_clear = {{5.0, 50.0, 3.0}, {95.0, 50.0, 3.0}};
  return generateForest(o);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
}

using Attack =
    std::function<void(const std::string& address, const std::atomic<bool>& stop, test::Outcomes& out)>;

void BM_GoodRobotUnderAttack(benchmark::State& state) {
  test::SecureFiles files("bench-abuse", {"steady", "greedy", "churner", "flooder", "opener", "thief"});
  test::ServerProcess server(files.config, {"--log-level", "error"});
  if (!server.running()) {
    state.SkipWithError(server.startError().c_str());
    return;
  }
  const std::vector<std::pair<std::string, Attack>> phases = {
      {"quiet", nullptr},
      {"streams",
       [&](const std::string& a, const std::atomic<bool>& stop, test::Outcomes& out) {
         while (!stop) test::openAndCloseStreams(a, files.as("opener"), "opener", 2000, stop, out);
       }},
      {"never_reads",
       [&](const std::string& a, const std::atomic<bool>& stop, test::Outcomes& out) {
         test::neverRead(a, files.as("greedy"), "greedy", stop, out);
       }},
      {"resolution_churn",
       [&](const std::string& a, const std::atomic<bool>& stop, test::Outcomes& out) {
         test::churnResolutions(a, files.as("churner"), "churner", stop, out);
       }},
      {"malformed",
       [&](const std::string& a, const std::atomic<bool>& stop, test::Outcomes& out) {
         test::malformed(a, files.as("flooder"), "flooder", stop, out);
       }},
      {"no_credentials", [&](const std::string& a, const std::atomic<bool>& stop,
                             test::Outcomes& out) { test::noCredentials(a, files.as(""), stop, out); }},
      {"takeover", [&](const std::string& a, const std::atomic<bool>& stop,
                       test::Outcomes& out) { test::takeOver(a, files.as("thief"), "steady", stop, out); }},
  };
  client::Client c(server.address(), files.as("steady"));
  auto robot = c.navigate("steady", "default");
  const CostMap base = forest500();
  (void)robot->sendMap(base);
  (void)robot->sendGoal({95.0, 50.0, 0.0}, 1);
  const RobotState start{{5.0, 50.0, 0.0}, 0.0};
  double quiet_p99 = 0.0;
  int failed = 0;
  for (auto _ : state) {
    int k = 0;
    for (const auto& [name, attack] : phases) {
      std::atomic<bool> stop{false};
      test::Outcomes outcomes;
      std::thread attacker;
      if (attack) attacker = std::thread([&, a = attack] { a(server.address(), stop, outcomes); });
      std::atomic<bool> sampling{true};
      std::atomic<std::size_t> rss_peak{0};
      std::thread sampler([&] {
        while (sampling) {
          rss_peak = std::max(rss_peak.load(), server.residentBytes());
          std::this_thread::sleep_for(50ms);
        }
      });
      if (attack) std::this_thread::sleep_for(1s);  // the attack under way
      std::vector<double> latency;
      auto next = Clock::now();
      for (int i = 0; i < g_cycles; ++i, ++k) {
        std::this_thread::sleep_until(next);
        next += 500ms;
        MapPatch patch = base.extractPatch(440, 440, 50, 50);
        for (auto& cell : patch.cells) cell = static_cast<std::uint8_t>(k % 2 == 0 ? 0 : 60);
        const auto t0 = Clock::now();
        const auto r = robot->cycleWith(&patch, start);
        latency.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        failed += r.ok() ? 0 : 1;
      }
      stop = true;
      if (attacker.joinable()) attacker.join();
      sampling = false;
      sampler.join();
      const double p99 = percentile(latency, 0.99);
      if (!attack) quiet_p99 = p99;
      state.counters[name + "_p50_ms"] = percentile(latency, 0.5);
      state.counters[name + "_p99_ms"] = p99;
      state.counters[name + "_p99_ratio"] = quiet_p99 > 0.0 ? p99 / quiet_p99 : 0.0;
      state.counters[name + "_rss_peak_mb"] = static_cast<double>(rss_peak.load()) / (1024.0 * 1024.0);
      if (attack) state.counters[name + "_attack_calls"] = outcomes.total();
      std::fprintf(stderr, "%-17s p50 %6.1f ms  p99 %6.1f ms  (%.2f x quiet)  server RSS peak %5.0f MB  %s\n",
                   name.c_str(), percentile(latency, 0.5), p99, quiet_p99 > 0.0 ? p99 / quiet_p99 : 0.0,
                   static_cast<double>(rss_peak.load()) / (1024.0 * 1024.0), outcomes.summary().c_str());
    }
  }
  state.counters["good_robot_failed_cycles"] = failed;
  if (!server.running()) state.SkipWithError("the server died");
}
BENCHMARK(BM_GoodRobotUnderAttack)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
}  // namespace tseasl::bench

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--cycles=", 9) == 0)
      tseasl::bench::g_cycles = std::max(2, std::atoi(argv[i] + 9));
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
