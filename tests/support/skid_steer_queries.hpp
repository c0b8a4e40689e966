#pragma once
// Boxed-in queries for skid-steer planning, on seeded forests and on Nav2's forests from
// ../shared/data (resampled to 0.2 m), shared by the tests and the benchmark: starts facing a tree
// less than 1 m ahead, facing the map edge, at the closed end of a dead-end pocket (walls carved
// into a copy of the map), and with the goal behind the robot. Seeded, so the same set everywhere.

#include "tseasl/core/evaluation.hpp"
#include "tseasl/core/forest.hpp"
#include "tseasl/core/grid_dijkstra.hpp"
#include "tseasl/core/map_io.hpp"
#include "tseasl/core/map_ops.hpp"

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace tseasl::test {

struct SkidQuery {
  std::string name;  ///< "<map> <kind> <n>"
  std::string kind;  ///< pocket, tree_ahead, map_edge, goal_behind
  std::shared_ptr<const CostMap> map;
  Pose2 start;
  Pose2 goal;
  /// No forward motion leaves the start (pockets, the map edge): a forward-only planner must find
  /// no path.
  bool forward_must_fail = false;
};

namespace detail {

inline Vec2 bodyToWorld(const Pose2& p, double x, double y) {
  return {p.x + std::cos(p.yaw) * x - std::sin(p.yaw) * y, p.y + std::sin(p.yaw) * x + std::cos(p.yaw) * y};
}

/// Marks lethal every cell whose centre lies in the rectangle [x0, x1] x [y0, y1] of pose p's frame.
inline void wall(CostMap& map, const Pose2& p, double x0, double y0, double x1, double y1) {
  const double r = map.resolution();
  const double reach =
      std::hypot(std::max(std::abs(x0), std::abs(x1)), std::max(std::abs(y0), std::abs(y1))) + r;
  const CellIndex lo = map.worldToCell(p.x - reach, p.y - reach);
  const CellIndex hi = map.worldToCell(p.x + reach, p.y + reach);
  for (int j = std::max(0, lo.j); j <= std::min(map.height() - 1, hi.j); ++j) {
    for (int i = std::max(0, lo.i); i <= std::min(map.width() - 1, hi.i); ++i) {
      const Vec2 c = map.cellCenter(i, j) - p.position();
      const double bx = std::cos(p.yaw) * c.x() + std::sin(p.yaw) * c.y();
      const double by = -std::sin(p.yaw) * c.x() + std::cos(p.yaw) * c.y();
      if (bx >= x0 && bx <= x1 && by >= y0 && by <= y1) map.set(i, j, cost::kLethal);
    }
  }
}

/// Whether a skid-steer robot can move at all from `s`: 2 m straight back, or a quarter turn in
/// place either way, is free (a start wedged between trees on every side has no way out for any
/// planner).
inline bool canMove(const CollisionChecker& checker, const Pose2& s) {
  bool back = true;
  for (double d = 0.05; d <= 2.0 && back; d += 0.05)
    back = !checker.inCollision({s.x - d * std::cos(s.yaw), s.y - d * std::sin(s.yaw), s.yaw});
  if (back) return true;
  for (const double sense : {1.0, -1.0}) {
    bool turn = true;
    for (double a = 0.005; a <= M_PI / 2 && turn; a += 0.005)
      turn = !checker.inCollision({s.x, s.y, s.yaw + sense * a});
    if (turn) return true;
  }
  return false;
}

/// Whether the goal can be reached from near the start through cells at least the footprint's
/// circumscribed radius from any obstacle and from the map's edge (a planner-independent test that
/// the query is solvable once the robot is out of its box).
inline bool reachable(const CollisionChecker& checker, const Pose2& start, const Pose2& goal) {
  const CostMap& map = checker.map();
  const double clearance = checker.robot().circumscribedRadius();
  const double r = map.resolution();
  const auto open = [&](int i, int j) {
    const double edge = std::min({i * r, j * r, (map.width() - 1 - i) * r, (map.height() - 1 - j) * r});
    return static_cast<double>(checker.distanceField().at(i, j)) >= clearance && edge >= clearance;
  };
  std::vector<float> weights(map.cells().size());
  for (int j = 0; j < map.height(); ++j)
    for (int i = 0; i < map.width(); ++i)
      weights[map.index(i, j)] = open(i, j) ? 1.0F : GridDijkstra::kInfinity;
  GridDijkstra reach;
  reach.reset(map.width(), map.height(), weights);
  const CellIndex g = map.worldToCell(goal.x, goal.y);
  if (!open(g.i, g.j)) return false;
  reach.addSource(g.i, g.j);
  // Some open cell within 4 m of the start (the box's mouth, room beside the tree).
  const CellIndex s = map.worldToCell(start.x, start.y);
  const int n = static_cast<int>(std::ceil(4.0 / r));
  for (int dj = -n; dj <= n; ++dj) {
    for (int di = -n; di <= n; ++di) {
      const int i = s.i + di;
      const int j = s.j + dj;
      if (!map.inBounds(i, j) || di * di + dj * dj > n * n || !open(i, j)) continue;
      if (std::isfinite(reach.value(i, j))) return true;
    }
  }
  return false;
}

inline std::shared_ptr<const CostMap> seededForest(std::uint64_t seed) {
  ForestOptions o;
  o.width_m = 60.0;
  o.height_m = 60.0;
  o.tree_cover = 0.08;
  o.brush_max_cost = 0;
  o.seed = seed;
  return std::make_shared<const CostMap>(generateForest(o));
}

}  // namespace detail

/// The set: 25 queries, 5 on each of three seeded forests and of 100by100_10 and 100by100_15.
inline std::vector<SkidQuery> skidSteerQueries(const std::filesystem::path& shared_data) {
  using detail::bodyToWorld;
  std::vector<std::pair<std::string, std::shared_ptr<const CostMap>>> maps;
  for (std::uint64_t seed : {31U, 32U, 33U})
    maps.emplace_back("forest" + std::to_string(seed), detail::seededForest(seed));
  for (const char* name : {"100by100_10", "100by100_15"}) {
    const CostMap raw = loadRosMap(shared_data / "ros_maps" / (std::string(name) + ".yaml"));
    maps.emplace_back(name, std::make_shared<const CostMap>(resampleConservative(raw, 0.2)));
  }
  const RobotModel robot = RobotModel::warthog();
  std::vector<SkidQuery> out;
  std::uint64_t salt = 0;
  for (const auto& [name, map] : maps) {
    SeededRandom rng(1000 + ++salt);
    const CollisionChecker checker(map, robot, UnknownCellPolicy{});
    // Exact at any distance (the checker's own field stops at the footprint's reach).
    const DistanceField clearance(*map, UnknownCellPolicy{});
    const double w = map->info().widthMetres();
    const double h = map->info().heightMetres();
    const auto randomPose = [&](double margin) {
      return Pose2{rng.uniform(margin, w - margin), rng.uniform(margin, h - margin),
                   rng.uniform(-M_PI, M_PI)};
    };
    // A goal 15-35 m from the start (or as `goal_at` says), reachable.
    const auto goalFor = [&](const CollisionChecker& c, const Pose2& s) -> std::optional<Pose2> {
      for (int tries = 0; tries < 400; ++tries) {
        const Pose2 g = randomPose(3.0);
        const double d = std::hypot(g.x - s.x, g.y - s.y);
        if (d < 15.0 || d > 35.0 || c.inCollision(g)) continue;
        if (detail::reachable(c, s, g)) return g;
      }
      return std::nullopt;
    };
    int made = 0;
    // A dead-end pocket carved round a start in open ground, the robot facing its closed end.
    for (int tries = 0; made < 1 && tries < 5000; ++tries) {
      const Pose2 s = randomPose(8.0);
      const CellIndex c = map->worldToCell(s.x, s.y);
      if (static_cast<double>(clearance.at(c.i, c.j)) < 5.0) continue;
      CostMap carved = *map;
      detail::wall(carved, s, 1.26, -1.6, 1.66, 1.6);     // 0.5 m ahead of the front
      detail::wall(carved, s, -3.0, 1.14, 1.66, 1.54);    // 0.45 m beside the left side
      detail::wall(carved, s, -3.0, -1.54, 1.66, -1.14);  // and the right
      auto pocket = std::make_shared<const CostMap>(std::move(carved));
      const CollisionChecker pc(pocket, robot, UnknownCellPolicy{});
      if (pc.inCollision(s)) continue;
      if (auto g = goalFor(pc, s)) {
        out.push_back({name + " pocket", "pocket", pocket, s, *g, true});
        ++made;
      }
    }
    // Facing a tree less than 1 m ahead: a lethal cell within 1 m of the front, across its width.
    made = 0;
    for (int tries = 0; made < 2 && tries < 200000; ++tries) {
      const Pose2 s = randomPose(3.0);
      if (checker.inCollision(s)) continue;
      bool tree = false;
      for (double x = 0.8; x <= 1.76 && !tree; x += 0.1) {
        for (double y = -0.6; y <= 0.6 && !tree; y += 0.1) {
          const Vec2 p = bodyToWorld(s, x, y);
          const CellIndex cell = map->worldToCell(p.x(), p.y());
          tree = map->inBounds(cell.i, cell.j) && map->at(cell.i, cell.j) == cost::kLethal;
        }
      }
      if (!tree || !detail::canMove(checker, s)) continue;
      if (auto g = goalFor(checker, s)) {
        out.push_back({name + " tree_ahead " + std::to_string(made), "tree_ahead", map, s, *g, false});
        ++made;
      }
    }
    // Facing the map's edge, the front 0.3 m from it.
    made = 0;
    for (int tries = 0; made < 1 && tries < 5000; ++tries) {
      const int side = static_cast<int>(rng.uniform(0.0, 4.0));
      const double along = rng.uniform(5.0, (side % 2 == 0 ? h : w) - 5.0);
      const double off = 0.76 + 0.3;
      const double jitter = rng.uniform(-0.15, 0.15);
      const Pose2 s = side == 0   ? Pose2{off, along, M_PI + jitter}
                      : side == 1 ? Pose2{along, off, -M_PI / 2 + jitter}
                      : side == 2 ? Pose2{w - off, along, jitter}
                                  : Pose2{along, h - off, M_PI / 2 + jitter};
      if (checker.inCollision(s)) continue;
      if (auto g = goalFor(checker, s)) {
        out.push_back({name + " map_edge", "map_edge", map, s, *g, true});
        ++made;
      }
    }
    // The goal 10-20 m behind the robot.
    made = 0;
    for (int tries = 0; made < 1 && tries < 20000; ++tries) {
      const Pose2 s = randomPose(3.0);
      if (checker.inCollision(s)) continue;
      const double back = rng.uniform(10.0, 20.0);
      const double bearing = s.yaw + M_PI + rng.uniform(-0.35, 0.35);
      const Pose2 g{s.x + back * std::cos(bearing), s.y + back * std::sin(bearing), bearing};
      if (!map->containsWorld(g.x, g.y) || g.x < 3 || g.y < 3 || g.x > w - 3 || g.y > h - 3) continue;
      if (checker.inCollision(g) || !detail::reachable(checker, s, g)) continue;
      out.push_back({name + " goal_behind", "goal_behind", map, s, g, false});
      ++made;
    }
  }
  return out;
}

}  // namespace tseasl::test
