#pragma once
// Fixed, seeded benchmark scenarios shared by the bench suites: Nav2's 100by100_10 forest
// (../shared/data) resampled to 0.2 m, and a query set of start / goal pairs 60-120 m apart whose
// Warthog footprints are free, drawn from a fixed seed.

#include "tseasl/core/evaluation.hpp"
#include "tseasl/core/forest.hpp"
#include "tseasl/core/grid_dijkstra.hpp"
#include "tseasl/core/map_io.hpp"
#include "tseasl/core/map_ops.hpp"
#include "tseasl/host/plugin_loader.hpp"

#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace tseasl::bench {

struct Query {
  Pose2 start;
  Pose2 goal;
};

inline std::shared_ptr<const CostMap> nav2Forest(const std::string& name, double resolution = 0.2) {
  const CostMap raw = loadRosMap(std::string(TSEASL_SHARED_DATA_DIR) + "/ros_maps/" + name + ".yaml");
  return std::make_shared<const CostMap>(resampleConservative(raw, resolution));
}

/// The same forest with a seeded brush layer (Perlin noise, traversal costs up to `max_cost`) on
/// its free cells, for the terrain-aware comparisons.
inline std::shared_ptr<const CostMap> withBrush(const CostMap& forest, int max_cost,
                                                std::uint64_t seed = 11) {
  CostMap out = forest;
  const PerlinNoise noise(seed);
  for (int j = 0; j < out.height(); ++j) {
    for (int i = 0; i < out.width(); ++i) {
      if (out.at(i, j) != cost::kFree) continue;
      const Vec2 c = out.cellCenter(i, j);
      const double b = std::clamp((noise.fractal(c.x() / 8.0, c.y() / 8.0, 3) - 0.05) / 0.5, 0.0, 1.0);
      out.set(i, j, static_cast<std::uint8_t>(std::lround(b * max_cost)));
    }
  }
  return std::make_shared<const CostMap>(std::move(out));
}

/// How querySet draws its queries: the lattice issue's set by default (60-120 m apart, start facing
/// the goal); with face_goal off, the start heading is drawn at random, so most plans begin with
/// a turn.
struct QueryRule {
  double min_distance_m = 60.0;
  double max_distance_m = 120.0;
  bool face_goal = true;
};

/// `count` queries by `rule`, both footprints free, and solvable by a planner-independent rule:
/// the 3 m straight ahead of the start are free (the lattices move forward only), and the goal is
/// reachable from the start through cells whose clearance is at least the footprint's
/// circumscribed radius.
inline std::vector<Query> querySet(const std::shared_ptr<const CostMap>& map, std::size_t count,
                                   std::uint64_t seed = 2024, const QueryRule& rule = {}) {
  const CollisionChecker checker(map, RobotModel::warthog(), UnknownCellPolicy{});
  std::vector<float> open(map->cells().size());
  const double clearance = RobotModel::warthog().circumscribedRadius();
  for (int j = 0; j < map->height(); ++j) {
    for (int i = 0; i < map->width(); ++i) {
      open[map->index(i, j)] =
          static_cast<double>(checker.distanceField().at(i, j)) >= clearance ? 1.0F : GridDijkstra::kInfinity;
    }
  }
  GridDijkstra reach;
  SeededRandom rng(seed);
  std::vector<Query> out;
  const double w = map->info().widthMetres();
  const double h = map->info().heightMetres();
  while (out.size() < count) {
    const double sx = rng.uniform(3.0, w - 3.0);
    const double sy = rng.uniform(3.0, h - 3.0);
    const double gx = rng.uniform(3.0, w - 3.0);
    const double gy = rng.uniform(3.0, h - 3.0);
    const double d = std::hypot(gx - sx, gy - sy);
    if (d < rule.min_distance_m || d > rule.max_distance_m) continue;
    const double bearing = std::atan2(gy - sy, gx - sx);
    const double yaw = rule.face_goal ? bearing : rng.uniform(-M_PI, M_PI);
    const Pose2 s{sx, sy, yaw};
    const Pose2 g{gx, gy, bearing};
    if (checker.inCollision(s) || checker.inCollision(g)) continue;
    bool ahead_free = true;
    for (double a = 0.1; a <= 3.0 && ahead_free; a += 0.1) {
      ahead_free = !checker.inCollision({sx + a * std::cos(yaw), sy + a * std::sin(yaw), yaw});
    }
    if (!ahead_free) continue;
    const CellIndex sc = map->worldToCell(sx, sy);
    const CellIndex gc = map->worldToCell(gx, gy);
    reach.reset(map->width(), map->height(), open);
    reach.addSource(gc.i, gc.j);
    if (!std::isfinite(reach.value(sc.i, sc.j))) continue;
    out.push_back({s, g});
  }
  return out;
}

/// The least duration of any trajectory from rest at `q.start` to rest within `goal_tolerance` of
/// `q.goal`: the straight line, at max_accel up to max_speed and max_decel down to rest. No planner
/// can beat it, so a planner's duration over it bounds what another planner could gain.
inline double restToRestLowerBound(const RobotModel& robot, const Query& q, double goal_tolerance) {
  const double d = std::max(0.0, (q.goal.position() - q.start.position()).norm() - goal_tolerance);
  const double v = robot.max_speed;
  const double a = robot.max_accel;
  const double b = robot.max_decel;
  const double ramps = v * v / (2.0 * a) + v * v / (2.0 * b);
  if (d >= ramps) return v / a + v / b + (d - ramps) / v;
  const double peak = std::sqrt(2.0 * d * a * b / (a + b));  // a triangle: never reaches max_speed
  return peak / a + peak / b;
}

/// A search space loaded from its .so in the build's plugin directory, configured for the Warthog
/// (or another robot model).
struct Planner {
  std::unique_ptr<host::PluginLoader> loader;
  std::shared_ptr<plugin::SearchSpace> space;
  std::shared_ptr<plugin::SearchContext> context;
  double configure_ms = 0.0;
};

inline Planner loadPlanner(const std::string& type, const plugin::ParameterMap& params = {},
                           const RobotModel& robot = RobotModel::warthog()) {
  Planner p;
  p.loader = std::make_unique<host::PluginLoader>(std::vector<std::filesystem::path>{TSEASL_PLUGIN_DIR});
  p.space = p.loader->createSearchSpace(type);
  const auto t0 = SteadyClock::now();
  if (auto st = p.space->configure(robot, params); !st.ok()) throw std::runtime_error(st.toString());
  p.configure_ms = std::chrono::duration<double, std::milli>(SteadyClock::now() - t0).count();
  p.context = host::makeContext(p.space);
  return p;
}

/// One plan by a new context on a new copy of the map, as a new session's first plan: the
/// distance field and the heuristic are part of the measured time (a context that planned
/// towards the same goal before would continue its heuristic search).
inline plugin::PlanResult planOnce(Planner& p, const std::shared_ptr<const CostMap>& base, const Query& q) {
  p.context = host::makeContext(p.space);
  auto map = std::make_shared<const CostMap>(*base);
  plugin::PlanResult r;
  if (auto st = p.context->plan({map, {q.start, 0.0}, q.goal, false, {}}, {}, r); !st.ok()) {
    throw std::runtime_error(st.toString());
  }
  return r;
}

inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace tseasl::bench
