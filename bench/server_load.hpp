#pragma once
// What the benchmarks that drive real servers share: the 500 x 500 forests, the cycle's patch, and
// robots at 1 Hz (each on its own forest, driving along what it is sent) with their latencies.

#include "server_process.hpp"
#include "tseasl/client/client.hpp"
#include "tseasl/core/forest.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace tseasl::bench {

using Clock = std::chrono::steady_clock;

inline std::filesystem::path defaultConfig() {
  return std::filesystem::path(TSEASL_SOURCE_DIR) / "deploy/config/default.yaml";
}

/// A 100 m x 100 m forest at 0.2 m (500 x 500 cells), start (5, 50) and goal (95, 50) clear.
inline CostMap forest500(std::uint64_t seed) {
  ForestOptions o;
  o.width_m = 100.0;
  o.height_m = 100.0;
  o.resolution = 0.2;
  o.tree_cover = 0.06;
  o.seed = seed;
  o.keep_clear = {{5.0, 50.0, 3.0}, {95.0, 50.0, 3.0}};
  return generateForest(o);
}
inline const RobotState kStart{{5.0, 50.0, 0.0}, 0.0};
inline const Pose2 kGoal{95.0, 50.0, 0.0};

/// The k-th cycle's patch: a 50 x 50 block in a corner, away from the route, alternating brush.
inline MapPatch patchFor(const CostMap& map, int k) {
  MapPatch p = map.extractPatch(440, 440, 50, 50);
  for (auto& c : p.cells) c = static_cast<std::uint8_t>(k % 2 == 0 ? 0 : 60);
  return p;
}

inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(
      std::min<double>(static_cast<double>(v.size() - 1), std::round(q * static_cast<double>(v.size() - 1))));
  return v[i];
}

inline double ms(Clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

/// Map, start and goal to a new session.
inline client::CallStatus sendWorld(client::Session& s, const CostMap& map) {
  if (auto st = s.sendMap(map); !st.ok()) return st;
  if (auto st = s.sendState(kStart); !st.ok()) return st;
  return s.sendGoal(kGoal, 1);
}

struct LoadFigures {
  std::vector<double> latencies;               ///< ms, request to result, of the cycles answered
  int failures = 0;                            ///< cycles not answered (shed, refused, stream errors)
  std::map<std::string, int> failure_reasons;  ///< what each failure was, counted
  int optimal = 0;                             ///< cycles whose search reached eps = 1
  int unplanned = 0;                           ///< cycles whose search found nothing in time
  double elapsed_s = 0.0;
};

/// One robot per map, each asking for a cycle with `deadline_ms` once a second for `seconds`
/// (their starts spread over the first second) and driving a second along each answer;
/// `after_robot` runs in each robot's thread when it is done (e.g. to sample memory).
inline LoadFigures driveRobots(client::Client& c, const std::vector<CostMap>& maps, double deadline_ms,
                               double seconds, const std::string& id_prefix,
                               const std::function<void()>& after_robot = {},
                               const client::SessionOptions& session = {}) {
  using namespace std::chrono_literals;
  LoadFigures f;
  std::mutex mutex;
  const auto fail = [&](const std::string& why) {
    std::lock_guard lock(mutex);
    ++f.failures;
    ++f.failure_reasons[why];
  };
  std::vector<std::thread> threads;
  const int robots = static_cast<int>(maps.size());
  const auto start = Clock::now();
  const auto end =
      start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  for (int r = 0; r < robots; ++r) {
    threads.emplace_back([&, r] {
      std::unique_ptr<client::Session> s;
      if (auto st = c.tryNavigate(id_prefix + std::to_string(r), "default", s, session); !st.ok()) {
        fail("navigate: " + st.toString());
        return;
      }
      if (auto st = sendWorld(*s, maps[static_cast<std::size_t>(r)]); !st.ok()) {
        fail("world: " + st.toString());
        return;
      }
      RobotState robot = kStart;
      auto next = start + std::chrono::milliseconds(1000 * r / robots);
      for (int k = 0; next < end; ++k) {
        std::this_thread::sleep_until(next);
        next += 1s;
        if (auto st = s->sendPatch(patchFor(maps[static_cast<std::size_t>(r)], k)); !st.ok()) {
          fail("patch: " + st.toString());
          continue;
        }
        if (auto st = s->sendState(robot); !st.ok()) {
          fail("state: " + st.toString());
          continue;
        }
        const auto t0 = Clock::now();
        client::CycleOptions co;
        co.deadline_ms = deadline_ms;
        auto out = s->cycle(co, 30s);
        const double latency = ms(Clock::now() - t0);
        if (!out.ok()) {
          fail("cycle: " + out.status.toString());
          continue;
        }
        {
          std::lock_guard lock(mutex);
          f.latencies.push_back(latency);
          const auto& search = out.result.search();
          if (search.found() && search.final_eps() == 1.0) ++f.optimal;
          if (!search.found()) ++f.unplanned;
        }
        // The robot drives one second along what it was sent (until close to the goal).
        const auto& t = out.result.selected();
        if (t.points_size() > 1 && t.points(t.points_size() - 1).s() > 10.0) {
          const v1::TrajectoryPoint* p = &t.points(0);
          for (const auto& q : t.points()) {
            if (q.t() > 1.0) break;
            p = &q;
          }
          robot = {{p->x(), p->y(), p->yaw()}, p->v()};
        }
      }
      if (after_robot) after_robot();
      if (auto st = s->close(); !st.ok()) fail("close: " + st.toString());
    });
  }
  for (auto& t : threads) t.join();
  f.elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
  return f;
}

/// A benchmark's main: each argument `own` takes (returns true for) is the benchmark's own, the
/// rest goes to Google Benchmark.
inline int benchmarkMain(int argc, char** argv, const std::function<bool(const std::string&)>& own) {
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (i == 0 || !own(argv[i])) rest.push_back(argv[i]);
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

/// The configuration startDefaultServer starts its server with (empty: defaultConfig()).
inline std::filesystem::path g_server_config;

/// The same with `--load_seconds=S`, which sets `load_seconds`, and `--server_config=FILE`, which
/// starts the servers of startDefaultServer with FILE (to compare a setting against the default in
/// the same session).
inline int benchmarkMain(int argc, char** argv, double& load_seconds) {
  return benchmarkMain(argc, argv, [&](const std::string& a) {
    if (a.rfind("--server_config=", 0) == 0) {
      g_server_config = a.substr(16);
      return true;
    }
    if (a.rfind("--load_seconds=", 0) != 0) return false;
    load_seconds = std::stod(a.substr(15));
    return true;
  });
}

/// A server with the default configuration (or --server_config's), settled (so that its resident memory can
/// be taken as the baseline), or null with the benchmark's error set.
inline std::unique_ptr<test::ServerProcess> startDefaultServer(benchmark::State& state) {
  auto server =
      std::make_unique<test::ServerProcess>(g_server_config.empty() ? defaultConfig() : g_server_config,
                                            std::vector<std::string>{"--log-level", "warn"});
  if (!server->running()) {
    state.SkipWithError(server->startError().c_str());
    return nullptr;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  return server;
}

}  // namespace tseasl::bench
