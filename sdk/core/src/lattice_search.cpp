#include "tseasl/core/lattice_search.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>

namespace tseasl {

LatticeFrame LatticeFrame::anchoredAt(const CostMap& map, int step, CellIndex anchor) {
  LatticeFrame f;
  f.step = step;
  f.origin_i = ((anchor.i % step) + step) % step;
  f.origin_j = ((anchor.j % step) + step) % step;
  f.width = std::max(0, (map.width() - f.origin_i + step - 1) / step);
  f.height = std::max(0, (map.height() - f.origin_j + step - 1) / step);
  return f;
}

LatticeFrame LatticeFrame::worldAnchored(const CostMap& map, int step) {
  // The map cell holding world (0, 0), possibly outside the map.
  const double r = map.resolution();
  const CellIndex zero{static_cast<int>(std::lround(-map.info().origin_x / r)),
                       static_cast<int>(std::lround(-map.info().origin_y / r))};
  return anchoredAt(map, step, zero);
}

std::pair<int, int> LatticeFrame::nearestPoint(CellIndex c) const {
  auto nearest = [this](int cell, int origin, int count) {
    const int k = static_cast<int>(std::lround(static_cast<double>(cell - origin) / step));
    return std::clamp(k, 0, std::max(0, count - 1));
  };
  return {nearest(c.i, origin_i, width), nearest(c.j, origin_j, height)};
}

LatticeMapData::LatticeMapData(std::shared_ptr<const CostMap> map, const RobotModel& robot,
                               const UnknownCellPolicy& policy, bool terrain_aware)
    : checker_(std::move(map), robot, policy, terrain_aware),
      surely_free_(static_cast<float>(checker_.surelyFreeDistance())),
      surely_colliding_(static_cast<float>(checker_.surelyCollidingDistance())),
      generation_([] {
        static std::atomic<std::uint64_t> next{1};
        return next.fetch_add(1, std::memory_order_relaxed);
      }()) {
  const auto speeds = robot.terrainSpeedTable(policy);
  for (std::size_t c = 0; c < speeds.size(); ++c) {
    inv_speed_[c] =
        speeds[c] > 0.0 ? static_cast<float>(1.0 / speeds[c]) : std::numeric_limits<float>::infinity();
    speed_[c] = static_cast<float>(speeds[c]);
  }
}

bool LatticeMapData::motionBlocked(const Motion& m, int i, int j) const {
  const CostMap& map = checker_.map();
  if (i + m.min_di < 0 || j + m.min_dj < 0 || i + m.max_di >= map.width() || j + m.max_dj >= map.height()) {
    return true;
  }
  const auto w = static_cast<std::ptrdiff_t>(map.width());
  const auto base = static_cast<std::ptrdiff_t>(map.index(i, j));
  const DistanceField& field = checker_.distanceField();
  field.ensure(i + m.min_di, j + m.min_dj, i + m.max_di, j + m.max_dj);
  const float* dist = field.data() + base;
  float min_dist = std::numeric_limits<float>::infinity();
  for (const auto& s : m.samples) min_dist = std::min(min_dist, dist[s.di + s.dj * w]);
  if (min_dist < surely_colliding_) return true;
  if (min_dist >= surely_free_) return false;
  const std::uint8_t* cells = map.cells().data() + base;
  const auto& policy = checker_.policy();
  for (const auto& c : m.swath) {
    if (policy.effective(cells[c.i + c.j * w]) == cost::kLethal) return true;
  }
  return false;
}

double LatticeMapData::motionCost(const Motion& m, int i, int j) const {
  if (motionBlocked(m, i, j)) return std::numeric_limits<double>::infinity();
  const auto w = static_cast<std::ptrdiff_t>(checker_.map().width());
  const std::uint8_t* cells =
      checker_.map().cells().data() + static_cast<std::ptrdiff_t>(checker_.map().index(i, j));
  float cost = 0.0F;
  for (const auto& s : m.samples)
    cost += s.ds * std::max(s.inv_curvature_cap, inv_speed_[cells[s.di + s.dj * w]]);
  // A turn in place costs its duration; reverse time its factor (both exact no-ops forwards).
  cost = m.turn_duration + m.cost_factor * cost;
  return std::isfinite(cost) ? static_cast<double>(cost) : std::numeric_limits<double>::infinity();
}

bool LatticeMapData::footprintBlocked(const std::vector<CellIndex>& footprint, int i, int j) const {
  const CostMap& map = checker_.map();
  if (!map.inBounds(i, j)) return true;
  if (checker_.distanceField().at(i, j) < surely_colliding_) return true;
  const auto& policy = checker_.policy();
  for (const auto& c : footprint) {
    const int ci = i + c.i;
    const int cj = j + c.j;
    if (!map.inBounds(ci, cj) || policy.effective(map.at(ci, cj)) == cost::kLethal) return true;
  }
  return false;
}

bool TimeHeuristic::Basis::sameAs(const Basis& o) const {
  return grid.width == o.grid.width && grid.height == o.grid.height && grid.resolution == o.grid.resolution &&
         grid.origin_x == o.grid.origin_x && grid.origin_y == o.grid.origin_y && goal == o.goal &&
         tolerance == o.tolerance && scale == o.scale && blocked_below == o.blocked_below &&
         inv_speed == o.inv_speed && blocking == o.blocking;
}

bool TimeHeuristic::changedCells(const CostMap& before, const CostMap& after,
                                 std::vector<std::uint32_t>& out) const {
  const int w = after.width();
  const int h = after.height();
  // A cell's weight reads the distance to blocking cells only against blocked_below.
  const int reach = static_cast<int>(std::ceil(std::max(0.0, static_cast<double>(basis_.blocked_below)) /
                                               after.resolution())) +
                    1;
  // Listed with repeats (the neighbourhoods overlap): beyond one per cell a new search is cheaper.
  const std::size_t limit = after.cells().size();
  const std::uint8_t* a = before.cells().data();
  const std::uint8_t* b = after.cells().data();
  for (int j = 0; j < h; ++j) {
    const std::size_t row = static_cast<std::size_t>(j) * static_cast<std::size_t>(w);
    if (std::memcmp(a + row, b + row, static_cast<std::size_t>(w)) == 0) continue;
    for (int i = 0; i < w; ++i) {
      const std::uint8_t x = a[row + static_cast<std::size_t>(i)];
      const std::uint8_t y = b[row + static_cast<std::size_t>(i)];
      if (x == y) continue;
      if (basis_.blocking[x] == basis_.blocking[y]) {
        out.push_back(dijkstra_.cellId(i, j));
      } else {
        for (int dj = std::max(0, j - reach); dj <= std::min(h - 1, j + reach); ++dj)
          for (int di = std::max(0, i - reach); di <= std::min(w - 1, i + reach); ++di)
            out.push_back(dijkstra_.cellId(di, dj));
      }
      if (out.size() > limit) return false;
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return true;
}

void TimeHeuristic::newSearch(const LatticeMapData& data, GridDijkstra::RowWeightFunction weight) {
  const CostMap& map = data.map();
  // Corner cutting allowed: a continuous motion may pass diagonally between two blocked cells.
  dijkstra_.reset(map.width(), map.height(), std::move(weight), true, weights_of_ == data.generation());
  sources_ = 0;
  const int reach = static_cast<int>(std::ceil(basis_.tolerance / map.resolution())) + 1;
  const CellIndex g = map.worldToCell(basis_.goal.x(), basis_.goal.y());
  for (int j = g.j - reach; j <= g.j + reach; ++j) {
    for (int i = g.i - reach; i <= g.i + reach; ++i) {
      if (!map.inBounds(i, j) || !std::isfinite(dijkstra_.weight(i, j))) continue;
      if ((map.cellCenter(i, j) - basis_.goal).norm() <= basis_.tolerance) {
        dijkstra_.addSource(i, j);
        ++sources_;
      }
    }
  }
}

void TimeHeuristic::reset(const LatticeMapData& data, const Vec2& goal, double goal_tolerance, double scale) {
  const CostMap& map = data.map();
  Basis basis;
  basis.grid = map.info();
  basis.goal = goal;
  basis.tolerance = goal_tolerance;
  basis.scale = scale;
  basis.blocked_below = static_cast<float>(data.checker().surelyCollidingDistance());
  for (std::size_t c = 0; c < 256; ++c) {
    basis.inv_speed[c] = data.invTerrainSpeed(static_cast<std::uint8_t>(c));
    basis.blocking[c] = data.checker().policy().effective(static_cast<std::uint8_t>(c)) == cost::kLethal;
  }
  const auto r = static_cast<float>(map.resolution());
  // Weights asked for where the search goes, a row of a few cells at a time (the distance
  // field's tiles with them).
  auto weight = [&data, blocked_below = basis.blocked_below, r](int i0, int j, int n, float* out) {
    const CostMap& m = data.map();
    const DistanceField& df = data.checker().distanceField();
    df.ensure(i0, j, i0 + n - 1, j);
    const std::size_t at = m.index(i0, j);
    const float* d = df.data() + at;
    const std::uint8_t* cells = m.cells().data() + at;
    for (int k = 0; k < n; ++k) {
      out[k] =
          d[k] < blocked_below ? std::numeric_limits<float>::infinity() : r * data.invTerrainSpeed(cells[k]);
    }
  };
  const bool same_basis = reuse_ && map_ != nullptr && basis.sameAs(basis_);
  scale_ = scale;
  const float fastest = *std::min_element(basis.inv_speed.begin(), basis.inv_speed.end());
  // 1e-4 relative: more than a float sum of a motion's steps can lose.
  straight_seconds_per_metre_ = std::isfinite(fastest) ? (1.0 - 1e-4) * static_cast<double>(fastest) : 0.0;
  std::vector<std::uint32_t> changed;
  if (same_basis && changedCells(*map_, map, changed)) {
    // The goal region's cells are the sources: a change there means other sources.
    const int reach = static_cast<int>(std::ceil(goal_tolerance / map.resolution())) + 2;
    const CellIndex g = map.worldToCell(goal.x(), goal.y());
    const bool at_goal = std::any_of(changed.begin(), changed.end(), [&](std::uint32_t p) {
      const int pw = map.width() + 2;
      const int i = static_cast<int>(p) % pw - 1;
      const int j = static_cast<int>(p) / pw - 1;
      return std::abs(i - g.i) <= reach && std::abs(j - g.j) <= reach;
    });
    if (!at_goal) {
      dijkstra_.updateWeights(weight, changed);
      last_reset_ = changed.empty() ? LastReset::kKept : LastReset::kRepaired;
      map_ = data.checker().mapPtr();
      weights_of_ = data.generation();
      return;
    }
  }
  basis_ = basis;
  newSearch(data, weight);
  last_reset_ = LastReset::kNew;
  map_ = data.checker().mapPtr();
  weights_of_ = data.generation();
}

std::vector<std::size_t> motionsAlong(const LatticeFrame& frame, const MotionTable& motions,
                                      const std::vector<std::uint32_t>& states) {
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k + 1 < states.size(); ++k) {
    const auto from = states[k];
    const auto to = states[k + 1];
    const auto& list = motions.forHeading(frame.heading(from));
    for (std::size_t m = 0; m < list.size(); ++m) {
      if (frame.lx(from) + list[m].dx == frame.lx(to) && frame.ly(from) + list[m].dy == frame.ly(to) &&
          list[m].end_heading == frame.heading(to)) {
        out.push_back(m);
        break;
      }
    }
  }
  return out;
}

Trajectory assembleLatticePath(const CostMap& map, const LatticeFrame& frame, const MotionTable& motions,
                               const std::vector<std::uint32_t>& states,
                               const std::vector<std::size_t>& motion_of) {
  Trajectory traj;
  if (states.empty()) return traj;
  auto pushPoint = [&traj](const Vec2& at, const Primitive::Sample& p, double s0, Direction direction) {
    TrajectoryPoint q;
    q.x = at.x() + p.pose.x;
    q.y = at.y() + p.pose.y;
    q.yaw = p.pose.yaw;
    q.kappa = p.kappa;
    q.s = s0 + p.s;
    q.direction = direction;
    traj.points.push_back(q);
  };
  const CellIndex c0 = frame.cell(states.front());
  const Vec2 origin0 = map.cellCenter(c0.i, c0.j);
  TrajectoryPoint first;
  first.x = origin0.x();
  first.y = origin0.y();
  first.yaw = HeadingSet::angle(frame.heading(states.front()));
  if (!motion_of.empty())
    first.direction = motions.forHeading(frame.heading(states.front()))[motion_of[0]].direction;
  traj.points.push_back(first);
  double s = 0.0;
  for (std::size_t k = 0; k + 1 < states.size(); ++k) {
    const int heading = frame.heading(states[k]);
    const Motion& m = motions.forHeading(heading)[motion_of[k]];
    const CellIndex c = frame.cell(states[k]);
    const Vec2 at = map.cellCenter(c.i, c.j);
    for (std::size_t p = 1; p < m.poses.size(); ++p) pushPoint(at, m.poses[p], s, m.direction);
    s += m.length;
  }
  return traj;
}

}  // namespace tseasl
