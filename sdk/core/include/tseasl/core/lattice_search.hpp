#pragma once
// Building blocks for searching a state lattice on a cost map, shared by the lattice search
// spaces: the lattice anchored on the map, the time-based 2D heuristic, the cost of a motion
// from a lattice point (duration at the speed caps, collision by distance field and swath), and
// the assembly of a path of motions into a trajectory.

#include "tseasl/core/costmap.hpp"
#include "tseasl/core/evaluation.hpp"
#include "tseasl/core/grid_dijkstra.hpp"
#include "tseasl/core/lattice.hpp"
#include "tseasl/core/robot_model.hpp"
#include "tseasl/core/stop_condition.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numbers>
#include <vector>

namespace tseasl {

/// Lattice points every `step` cells, anchored so that a given cell is a lattice point. State id
/// = ((ly * width + lx) * 16 + heading).
struct LatticeFrame {
  int step = 1;
  int origin_i = 0;  ///< cell of lattice point (0, 0)
  int origin_j = 0;
  int width = 0;  ///< lattice points per row
  int height = 0;

  static LatticeFrame anchoredAt(const CostMap& map, int step, CellIndex anchor);
  /// Lattice points on the world grid: at the cells whose index counted from the cell at world
  /// (0, 0) is a multiple of `step`, so two maps that differ by a shift of whole cells (a robot's
  /// map growing, a rolling window) give the same lattice in the world.
  static LatticeFrame worldAnchored(const CostMap& map, int step);
  /// The lattice point nearest to cell c (clamped to the frame).
  [[nodiscard]] std::pair<int, int> nearestPoint(CellIndex c) const;
  [[nodiscard]] std::size_t numStates() const {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * kNumHeadings;
  }
  [[nodiscard]] std::uint32_t id(int lx, int ly, int k) const {
    return static_cast<std::uint32_t>((ly * width + lx) * kNumHeadings + k);
  }
  [[nodiscard]] int heading(std::uint32_t id) const { return static_cast<int>(id % kNumHeadings); }
  [[nodiscard]] int lx(std::uint32_t id) const { return static_cast<int>(id / kNumHeadings) % width; }
  [[nodiscard]] int ly(std::uint32_t id) const { return static_cast<int>(id / kNumHeadings) / width; }
  [[nodiscard]] CellIndex cell(std::uint32_t id) const {
    return {origin_i + lx(id) * step, origin_j + ly(id) * step};
  }
  [[nodiscard]] bool contains(int lx_, int ly_) const {
    return lx_ >= 0 && ly_ >= 0 && lx_ < width && ly_ < height;
  }
};

/// Per-map data every lattice plan needs: the collision checker (with its distance field) and the
/// speed table under the unknown-cell policy. Built once per map and reused while it is unchanged.
class LatticeMapData {
 public:
  /// `terrain_aware`: the checker holds the robot to its attitude limits on a map with elevation.
  LatticeMapData(std::shared_ptr<const CostMap> map, const RobotModel& robot, const UnknownCellPolicy& policy,
                 bool terrain_aware = false);

  [[nodiscard]] const CostMap& map() const { return checker_.map(); }
  [[nodiscard]] const CollisionChecker& checker() const { return checker_; }
  [[nodiscard]] float invTerrainSpeed(std::uint8_t cell) const { return inv_speed_[cell]; }
  [[nodiscard]] float terrainSpeed(std::uint8_t cell) const { return speed_[cell]; }
  /// Unique to this object among all built in the process: derived data (the heuristic's
  /// weights) made from it stays valid while the generation is the same.
  [[nodiscard]] std::uint64_t generation() const { return generation_; }

  /// True when motion `m` from cell (i, j) leaves the map or its swath touches a blocking cell: a
  /// distance-field test on the centre-line samples first (surely free or surely colliding),
  /// the swath's cells only when it cannot decide.
  [[nodiscard]] bool motionBlocked(const Motion& m, int i, int j) const;
  /// How far (cells, along either axis) from a motion's source cell the cells motionBlocked reads
  /// may lie, for motions whose samples and swath lie within `motion_reach` cells of it: the
  /// distance field's decisions look a surely-free distance beyond the samples.
  [[nodiscard]] int blockedReach(int motion_reach) const {
    return motion_reach + static_cast<int>(std::ceil(checker_.surelyFreeDistance() / map().resolution())) + 1;
  }
  /// Duration (s) of motion `m` from cell (i, j) at the per-sample speed caps (curvature, max
  /// speed, terrain), ignoring acceleration; +inf when motionBlocked.
  [[nodiscard]] double motionCost(const Motion& m, int i, int j) const;
  /// True when a footprint (cells relative to (i, j), e.g. MotionTable::startFootprint) placed at
  /// cell (i, j) leaves the map or touches a blocking cell.
  [[nodiscard]] bool footprintBlocked(const std::vector<CellIndex>& footprint, int i, int j) const;

 private:
  CollisionChecker checker_;
  std::array<float, 256> inv_speed_{};
  std::array<float, 256> speed_{};
  float surely_free_;
  float surely_colliding_;
  std::uint64_t generation_;
};

/// The 2D time heuristic (ALGORITHMS.md section 2): 8-connected Dijkstra from every cell within
/// the goal tolerance, a step costing its length over the terrain speed of the cells, cells
/// where the robot's centre surely collides blocked. `scale` multiplies every value (use
/// kOctileAdmissibleScale for an admissible heuristic against continuous motions). With the
/// straight line on (setStraightLine, the default), a value is at least the straight line from the
/// cell's centre to the goal region at the fastest terrain speed: no motion covers the distance
/// faster, and in the open, where the scaled octile steps undercut it by up to 7.6 %, it is the
/// tighter of the two (Nav2's Smac planners take the larger of an obstacle and a distance heuristic
/// the same way). A tighter heuristic is what the last (eps = 1) iteration of an anytime search
/// pays for: on the stability experiment's forests it expanded 3 to 5 x fewer states.
///
/// Reuse across plans (on unless setReuse(false)): a reset towards the same goal on a map of the
/// same grid continues the last search, repaired where the cells changed
/// (GridDijkstra::updateWeights), instead of starting again; the values are a new search's, so
/// the plans are too. A new goal, tolerance, scale, grid (size, resolution, origin), speed table or
/// blocking rule, or a change within the goal region (its sources), starts a new search.
class TimeHeuristic {
 public:
  void reset(const LatticeMapData& data, const Vec2& goal, double goal_tolerance, double scale);
  /// Seconds from cell (i, j) to the goal region: the grid search's (scaled), or the straight
  /// line's where that is more; +inf if unreachable.
  [[nodiscard]] double at(int i, int j) {
    const double grid = dijkstra_.value(i, j) * scale_;
    if (!straight_line_) return grid;
    // The cell's centre (cell (0, 0)'s, then whole cells on) against the goal of the last search.
    const double r = basis_.grid.resolution;
    const double dx = basis_.grid.origin_x + 0.5 * r + i * r - basis_.goal.x();
    const double dy = basis_.grid.origin_y + 0.5 * r + j * r - basis_.goal.y();
    return std::max(grid, (std::sqrt(dx * dx + dy * dy) - basis_.tolerance) * straight_seconds_per_metre_);
  }
  /// A hint that at(i, j) is about to be asked.
  void prefetch(int i, int j) const { dijkstra_.prefetch(i, j); }
  [[nodiscard]] bool hasSources() const { return sources_ > 0; }
  [[nodiscard]] std::uint64_t expansions() const { return dijkstra_.expansions(); }
  void expandAll() { dijkstra_.expandAll(); }
  /// Bytes of the grid search's records in memory.
  [[nodiscard]] std::size_t scratchBytes() const { return dijkstra_.scratchBytes(); }
  void setReuse(bool reuse) { reuse_ = reuse; }
  /// Whether at() also takes the straight line to the goal region.
  void setStraightLine(bool on) { straight_line_ = on; }
  /// While set, at() stops searching once `stop`'s deadline has passed or it is cancelled and
  /// answers a lower bound instead (GridDijkstra::setInterrupt): the plan's search then stops on
  /// time instead of waiting for a heuristic search across a large map. An expansion cap does not
  /// interrupt it (experiments capped by expansions stay independent of the machine's speed).
  /// nullptr: never.
  void setStop(const StopCondition* stop) {
    if (stop == nullptr) {
      dijkstra_.setInterrupt({});
      return;
    }
    dijkstra_.setInterrupt([stop] {
      const StopReason r = stop->check(0, true);
      return r == StopReason::kDeadline || r == StopReason::kCancelled;
    });
  }
  /// How the last reset went: a new search, the last one kept as it was (same map), or repaired.
  enum class LastReset { kNew, kKept, kRepaired };
  [[nodiscard]] LastReset lastReset() const { return last_reset_; }

 private:
  /// What the last search's values depend on besides the cells.
  struct Basis {
    GridInfo grid;
    Vec2 goal = Vec2::Zero();
    double tolerance = 0.0;
    double scale = 0.0;
    float blocked_below = 0.0F;
    std::array<float, 256> inv_speed{};
    std::array<bool, 256> blocking{};
    [[nodiscard]] bool sameAs(const Basis& o) const;
  };
  /// The cells whose weight may differ between `before` and `after` (same grid): those whose value
  /// changed, and those near enough to a cell whose blocking changed to see it in their distance;
  /// false when there are too many for a repair to pay.
  [[nodiscard]] bool changedCells(const CostMap& before, const CostMap& after,
                                  std::vector<std::uint32_t>& out) const;
  void newSearch(const LatticeMapData& data, GridDijkstra::RowWeightFunction weight);

  GridDijkstra dijkstra_;
  /// The least seconds per metre of any cell (the straight line's speed), shaved so that float
  /// sums of the same motions never come out below it.
  double straight_seconds_per_metre_ = 0.0;
  bool straight_line_ = true;
  std::uint64_t weights_of_ = 0;        ///< the LatticeMapData generation the grid's weights come from
  std::shared_ptr<const CostMap> map_;  ///< the map of the last reset (for the next one's changes)
  Basis basis_;
  bool reuse_ = true;
  LastReset last_reset_ = LastReset::kNew;
  double scale_ = 1.0;
  int sources_ = 0;
};

/// Where a lattice search may end: lattice points within `tolerance` metres of the goal, at a
/// lattice heading within `heading_tolerance` of the goal's (any heading when that is pi or more).
struct GoalRegion {
  Pose2 goal;
  double tolerance = 1.0;
  double heading_tolerance = std::numbers::pi;

  /// Tolerances at or above this accept any heading (the parameters' "pi ignores it").
  static constexpr double kAnyHeading = std::numbers::pi - 1e-5;
  [[nodiscard]] bool contains(const Vec2& position, int heading) const {
    if ((position - goal.position()).norm() > tolerance) return false;
    return heading_tolerance >= kAnyHeading ||
           angleDistance(HeadingSet::angle(heading), goal.yaw) <= heading_tolerance;
  }
};

/// The plain lattice as a graph for AraStar: states (x, y, heading), successors by the motion
/// table (those the filter allows), edge cost = motionCost, heuristic from a TimeHeuristic, goal
/// states those in the goal region.
class PlainLatticeGraph {
 public:
  PlainLatticeGraph(const LatticeFrame& frame, const LatticeMapData& data, const MotionTable& motions,
                    TimeHeuristic& heuristic, const GoalRegion& goal, MotionFilter filter = {})
      : frame_(frame), data_(data), motions_(motions), heuristic_(heuristic), goal_(goal), filter_(filter) {}
  /// The motions that may leave `start`: a robot that moves goes on the way it moves first (it
  /// could not change direction where it is; it brakes within that first motion, a lattice step
  /// or more long, if the plan changes direction after it).
  void restrictStart(std::uint32_t start, MotionFilter filter, bool forward) {
    start_ = start;
    start_filter_ = filter;
    start_forward_ = forward;
  }

  [[nodiscard]] std::size_t numStates() const { return frame_.numStates(); }
  double heuristic(std::uint32_t s) {
    const CellIndex c = frame_.cell(s);
    return heuristic_.at(c.i, c.j);
  }
  [[nodiscard]] bool isGoal(std::uint32_t s) const {
    const CellIndex c = frame_.cell(s);
    return goal_.contains(data_.map().cellCenter(c.i, c.j), frame_.heading(s));
  }
  template <class F>
  void forEachSuccessor(std::uint32_t s, F&& f) {
    const int k = frame_.heading(s);
    const int lx = frame_.lx(s);
    const int ly = frame_.ly(s);
    const CellIndex c = frame_.cell(s);
    const auto& motions = motions_.forHeading(k);
    const bool from_start = s == start_;
    for (const Motion& mo : motions) {
      if (!filter_.allows(mo.direction)) continue;
      if (from_start &&
          (!start_filter_.allows(mo.direction) || (!start_forward_ && mo.direction == Direction::kForward))) {
        continue;
      }
      const int nx = lx + mo.dx;
      const int ny = ly + mo.dy;
      if (!frame_.contains(nx, ny)) continue;
      const std::uint32_t t = frame_.id(nx, ny, mo.end_heading);
      // A motion that cannot lower the successor's g, or lead below the best solution's cost, is
      // neither checked nor costed.
      if constexpr (requires { f.improves(t, 0.0); }) {
        if (!f.improves(t, static_cast<double>(mo.free_cost))) continue;
      }
      if constexpr (requires { f.budget(); }) {
        const CellIndex tc = frame_.cell(t);
        if (static_cast<double>(mo.free_cost) + heuristic_.at(tc.i, tc.j) >= f.budget()) continue;
      }
      const double cost = data_.motionCost(mo, c.i, c.j);
      if (cost < std::numeric_limits<double>::infinity()) f(t, cost);
    }
  }

 private:
  const LatticeFrame& frame_;
  const LatticeMapData& data_;
  const MotionTable& motions_;
  TimeHeuristic& heuristic_;
  GoalRegion goal_;
  MotionFilter filter_;
  std::uint32_t start_ = std::numeric_limits<std::uint32_t>::max();
  MotionFilter start_filter_;
  bool start_forward_ = true;
};

/// 8-connected grid paths are up to 1.0824 x longer than straight lines (at 22.5 degrees):
/// dividing by it makes the grid heuristic a lower bound for motions in any direction.
inline constexpr double kOctileAdmissibleScale = 1.0 / 1.0823922002923940;

/// For each consecutive pair of states on a path, the index of the motion that joins them (in
/// the motion table of the first state's heading).
[[nodiscard]] std::vector<std::size_t> motionsAlong(const LatticeFrame& frame, const MotionTable& motions,
                                                    const std::vector<std::uint32_t>& states);

/// The poses of a path of lattice states joined by motions, in world coordinates, with arc
/// length and curvature from the primitives. `motion_of[k]` is the motion index from state k to
/// k + 1 in the motion table of state k's heading.
[[nodiscard]] Trajectory assembleLatticePath(const CostMap& map, const LatticeFrame& frame,
                                             const MotionTable& motions,
                                             const std::vector<std::uint32_t>& states,
                                             const std::vector<std::size_t>& motion_of);

}  // namespace tseasl
