// The planning service under gRPC. (1) Overhead: one cycle through a real tseasl-server process
// (a 50 x 50 patch of a 500 x 500 map, the state, the cycle request, the result) against the same
// cycle in-process (patch applied copy-on-write, the same profile's contexts). (2) Load: 1, 4, 16
// and 64 robots, each on its own 500 x 500 forest, each asking for one cycle per second:
// cycles served per second, p50 / p99 latency, server memory. (3) TLS: the same cycle through a
// plaintext server and through a mutual-TLS server with authentication, interleaved, so that the
// difference of their transport overheads is TLS's cost per cycle.
//
//   tseasl_server_bench --benchmark_out=server.json --benchmark_out_format=json
//   tseasl_server_bench --benchmark_filter=Load --load_seconds=30

#include "server_load.hpp"
#include "server_process.hpp"

#include "tseasl/client/client.hpp"
#include "tseasl/core/forest.hpp"
#include "tseasl/host/registry.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <mutex>
#include <thread>

namespace tseasl::bench {
namespace {

using namespace std::chrono_literals;

double g_load_seconds = 20.0;

void BM_CycleOverhead(benchmark::State& state) {
  constexpr int kCycles = 100;
  const CostMap base = forest500(42);

  // In-process: the default profile's plugins, as the server configures them.
  std::vector<std::string> errors;
  const auto config = host::loadConfigFile(defaultConfig(), errors);
  const auto registry = host::Registry::build(config, {TSEASL_PLUGIN_DIR}, errors);
  if (!errors.empty()) {
    state.SkipWithError(errors.front().c_str());
    return;
  }
  const host::ResolvedProfile& profile = *registry->profile("default");
  auto search = host::makeContext(profile.search_space);
  auto arbiter = host::makeContext(profile.arbiter);

  test::ServerProcess server(defaultConfig());
  if (!server.running()) {
    state.SkipWithError(server.startError().c_str());
    return;
  }
  client::Client c(server.address());
  auto session = c.navigate("bench", "default");
  if (auto st = sendWorld(*session, base); !st.ok()) {
    state.SkipWithError(st.toString().c_str());
    return;
  }

  std::vector<double> inprocess, through_server, overhead;
  for (auto _ : state) {
    auto map = std::make_shared<const CostMap>(base);
    for (int k = 0; k < kCycles; ++k) {
      const auto t0 = Clock::now();
      auto next = std::make_shared<CostMap>(*map);
      next->applyPatch(patchFor(*next, k));
      map = next;
      plugin::CycleInput in{map, kStart, kGoal, 1, static_cast<std::uint64_t>(k + 1), false, {}};
      plugin::CycleResult out;
      if (!arbiter->runCycle(in, *search, StopCondition{}, out).ok())
        state.SkipWithError("in-process cycle failed");
      inprocess.push_back(ms(Clock::now() - t0));

      const auto t1 = Clock::now();
      const MapPatch patch = patchFor(base, k);
      auto r = session->cycleWith(&patch, kStart);
      const double wall = ms(Clock::now() - t1);
      if (!r.ok()) {
        state.SkipWithError(r.status.toString().c_str());
        return;
      }
      through_server.push_back(wall);
      overhead.push_back(wall - r.result.cycle_ms());
    }
  }
  state.counters["inprocess_ms_p50"] = percentile(inprocess, 0.5);
  state.counters["server_ms_p50"] = percentile(through_server, 0.5);
  state.counters["overhead_vs_inprocess_ms_p50"] =
      percentile(through_server, 0.5) - percentile(inprocess, 0.5);
  state.counters["overhead_ms_p50"] = percentile(overhead, 0.5);
  state.counters["overhead_ms_p99"] = percentile(overhead, 0.99);
  state.counters["cycles"] = static_cast<double>(overhead.size());
}
BENCHMARK(BM_CycleOverhead)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

/// A copy of the default configuration with lines added to its server section.
std::filesystem::path configWithServerLines(const std::filesystem::path& dir, const std::string& lines) {
  std::ifstream in(defaultConfig());
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find("server:\n");
  text.insert(at + 8, lines);
  const auto file = dir / "config.yaml";
  std::ofstream(file) << text;
  return file;
}

void BM_TlsOverhead(benchmark::State& state) {
  constexpr int kCycles = 100;
  const auto dir = test::scratchDir("bench-tls");
  const std::string pki = (dir / "pki").string();
  const std::string make = std::string(TSEASL_SOURCE_DIR) + "/scripts/make-pki.sh " + pki +
                           " --client bench=spiffe://bench/robot/bench >/dev/null";
  if (std::system(make.c_str()) != 0) {
    state.SkipWithError("scripts/make-pki.sh failed (openssl installed?)");
    return;
  }
  std::ofstream(dir / "ids.yaml")
      << "identities:\n  spiffe://bench/robot/bench: {role: robot, robot_id: bench}\n";
  const auto tls_config = configWithServerLines(
      dir,
      "  tls: {cert_file: " + pki + "/server.pem, key_file: " + pki + "/server.key, client_ca_file: " + pki +
          "/ca.pem, client_auth: require}\n  auth: {tokens_file: " + (dir / "ids.yaml").string() + "}\n");
  test::ServerProcess plain(defaultConfig());
  test::ServerProcess secure(tls_config);
  if (!plain.running() || !secure.running()) {
    state.SkipWithError((plain.startError() + secure.startError()).c_str());
    return;
  }
  client::ChannelOptions mtls;
  mtls.ca_file = pki + "/ca.pem";
  mtls.cert_file = pki + "/bench.pem";
  mtls.key_file = pki + "/bench.key";
  client::Client plain_client(plain.address());
  client::Client secure_client(secure.address(), mtls);
  const CostMap base = forest500(42);
  std::vector<std::unique_ptr<client::Session>> sessions;
  for (auto* c : {&plain_client, &secure_client}) {
    sessions.push_back(c->navigate("bench", "default"));
    if (auto st = sendWorld(*sessions.back(), base); !st.ok()) {
      state.SkipWithError(st.toString().c_str());
      return;
    }
  }
  std::vector<double> overhead[2];
  for (auto _ : state) {
    for (int k = 0; k < kCycles; ++k) {
      const MapPatch patch = patchFor(base, k);
      for (int s = 0; s < 2; ++s) {
        const auto t0 = Clock::now();
        auto r = sessions[s]->cycleWith(&patch, kStart);
        const double wall = ms(Clock::now() - t0);
        if (!r.ok()) {
          state.SkipWithError(r.status.toString().c_str());
          return;
        }
        overhead[s].push_back(wall - r.result.cycle_ms());
      }
    }
  }
  sessions.clear();
  std::filesystem::remove_all(dir);
  state.counters["plaintext_overhead_ms_p50"] = percentile(overhead[0], 0.5);
  state.counters["tls_overhead_ms_p50"] = percentile(overhead[1], 0.5);
  state.counters["tls_cost_ms_p50"] = percentile(overhead[1], 0.5) - percentile(overhead[0], 0.5);
  state.counters["plaintext_overhead_ms_p99"] = percentile(overhead[0], 0.99);
  state.counters["tls_overhead_ms_p99"] = percentile(overhead[1], 0.99);
  state.counters["cycles"] = static_cast<double>(overhead[1].size());
}
BENCHMARK(BM_TlsOverhead)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Load(benchmark::State& state) {
  const int robots = static_cast<int>(state.range(0));
  // The robot's planning budget per cycle, counted from its request (0: the plugin's own 1 s).
  const double deadline_ms = static_cast<double>(state.range(1));
  // skid_steer:1: robots that say in their hello that they reverse and turn in place, as a
  // Warthog does; 0: forward-only robots (clients that predate those motions; the figures before
  // 2026-12-18). Two of the 32 forests box a forward-only robot in at its start.
  const bool skid_steer = state.range(2) != 0;
  std::vector<CostMap> maps;
  for (int r = 0; r < robots; ++r) maps.push_back(forest500(1000 + static_cast<std::uint64_t>(r)));
  const auto server_process = startDefaultServer(state);
  if (!server_process) return;
  const test::ServerProcess& server = *server_process;
  const double rss_before = static_cast<double>(server.residentBytes());
  client::Client c(server.address());
  std::atomic<double> rss_peak{rss_before};
  for (auto _ : state) {
    const LoadFigures f = driveRobots(
        c, maps, deadline_ms, g_load_seconds, "load-",
        [&] { rss_peak = std::max(rss_peak.load(), static_cast<double>(server.residentBytes())); },
        skid_steer ? client::SessionOptions(MotionFilter{true, true}) : client::SessionOptions{});
    const auto& latencies = f.latencies;
    const double elapsed = f.elapsed_s;
    const int optimal = f.optimal, unplanned = f.unplanned;
    const int failures = f.failures;
    for (const auto& [why, n] : f.failure_reasons) std::cerr << "failed " << n << " x: " << why << "\n";
    state.counters["robots"] = robots;
    state.counters["cycles_per_s"] = static_cast<double>(latencies.size()) / elapsed;
    state.counters["requested_per_s"] = robots;
    state.counters["latency_ms_p50"] = percentile(latencies, 0.5);
    state.counters["latency_ms_p99"] = percentile(latencies, 0.99);
    state.counters["failures"] = failures;
    state.counters["deadline_ms"] = deadline_ms;
    state.counters["share_eps1"] =
        latencies.empty() ? 0.0 : static_cast<double>(optimal) / static_cast<double>(latencies.size());
    state.counters["share_unplanned"] =
        latencies.empty() ? 0.0 : static_cast<double>(unplanned) / static_cast<double>(latencies.size());
    state.counters["server_rss_mb"] = rss_peak.load() / 1e6;
    state.counters["rss_per_session_mb"] = (rss_peak.load() - rss_before) / 1e6 / robots;
  }
}
// Robots that give each cycle a 150 ms budget, counted from the request (ARA* is anytime: it
// publishes the best solution found by then); for reference, 16 robots at 200 ms and 16 that let
// every search run to its own 1 s budget; and 16 and 32 skid-steer robots.
BENCHMARK(BM_Load)
    ->ArgNames({"robots", "deadline_ms", "skid_steer"})
    ->Args({1, 150, 0})
    ->Args({4, 150, 0})
    ->Args({16, 150, 0})
    ->Args({32, 150, 0})
    ->Args({64, 150, 0})
    ->Args({16, 200, 0})
    ->Args({16, 0, 0})
    ->Args({16, 150, 1})
    ->Args({32, 150, 1})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace tseasl::bench

int main(int argc, char** argv) {
  return tseasl::bench::benchmarkMain(argc, argv, tseasl::bench::g_load_seconds);
}
