#pragma once
// The search-space plugin interface: plans t_now on a cost map and evaluates a given path.
//
// Manager / context split: a SearchSpace is loaded and configured once per configuration entry
// and robot model (precomputing control sets, swaths, lookup tables, shared read-only); every
// robot session gets its own SearchContext (search scratch memory, caches of the session's map).
// Nothing mutable is shared between contexts, so contexts of one manager may run concurrently.
//
// No exception leaves these methods: failures are Status values (see status.hpp).

#include "tseasl/core/ara_star.hpp"
#include "tseasl/core/costmap.hpp"
#include "tseasl/core/evaluation.hpp"
#include "tseasl/core/lattice.hpp"
#include "tseasl/core/robot_model.hpp"
#include "tseasl/core/stop_condition.hpp"
#include "tseasl/core/trajectory.hpp"
#include "tseasl/core/trajectory_repair.hpp"
#include "tseasl/plugin/parameters.hpp"
#include "tseasl/plugin/status.hpp"

#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace tseasl::plugin {

struct PlanRequest {
  std::shared_ptr<const CostMap> map;  ///< immutable; contexts may cache by pointer
  RobotState start;                    ///< map frame; speed negative while reversing
  Pose2 goal;                          ///< map frame; reached within the plugin's goal tolerance
  bool record_search_sets = false;     ///< fill PlanResult::open_nodes / closed_nodes
  /// Which of the robot model's skid-steer motions this plan may use (a client that cannot follow
  /// reverse motion or turns in place asks for forward-only plans).
  MotionFilter motions;
};

struct PlanResult {
  bool found = false;
  Trajectory trajectory;  ///< timed with the full velocity profile, start speed to rest
  /// The comparison cost (s): the duration of `trajectory`, its reverse time weighted by the
  /// robot's reverse.cost_factor.
  double cost = 0.0;
  std::vector<SolutionStats> solutions;  ///< ARA*'s anytime solutions, in order
  double final_eps = 0.0;                ///< bound proven for the best solution (+inf: none)
  StopReason stop = StopReason::kNone;   ///< why the search ended early, kNone if it completed
  bool no_path = false;                  ///< the search space was exhausted without a path
  std::uint64_t expansions = 0;
  bool via_detour = false;  ///< repair(): the request's detour joined back to the reference
  /// repair(): what it cannot do when it found nothing for another reason than the search (a
  /// window that holds a cusp or a turn in place); empty otherwise.
  std::string cannot;
  double heuristic_ms = 0.0;  ///< heuristic work done during the plan
  /// How the plan's heuristic search began: "new", "kept" (the last one, on the same map) or
  /// "repaired" (the last one, where the map changed); empty for a search space without one.
  std::string heuristic_search;
  /// Bytes the context keeps in memory between plans after this one (its search records, distance
  /// field, heuristic), for the server's per-session accounting.
  std::uint64_t context_bytes = 0;
  double first_solution_ms = 0.0;  ///< from the start of plan() to the first solution
  double planning_ms = 0.0;        ///< the whole plan() call
  std::vector<Vec2> open_nodes;    ///< world positions, when requested
  std::vector<Vec2> closed_nodes;
};

struct EvaluateRequest {
  std::shared_ptr<const CostMap> map;
  Trajectory path;           ///< geometry (x, y, yaw, kappa, s); speeds and times are recomputed
  double start_speed = 0.0;  ///< m/s at the path's first point
};

struct RepairRequest {
  std::shared_ptr<const CostMap> map;
  Trajectory reference;      ///< t_prev': the previous trajectory trimmed at the robot
  double start_speed = 0.0;  ///< m/s at the reference's first point
  RepairOptions options;     ///< the lateral lattice (stations, offsets, deadline-free settings)
  /// A collision-free trajectory from the same start (the arbiter's t_now), joined back to the
  /// reference (rejoinFromDetour) when the lattice finds no repair or only one slower than
  /// `detour_when_slower_than` seconds; the cheaper of the two is returned. Empty: none.
  Trajectory detour;
  double detour_when_slower_than = std::numeric_limits<double>::infinity();
};

class SearchContext {
 public:
  virtual ~SearchContext() = default;
  SearchContext() = default;
  SearchContext(const SearchContext&) = delete;
  SearchContext& operator=(const SearchContext&) = delete;

  /// Plans from request.start to request.goal. OK with found = false when there is no path or the
  /// stop condition fired before the first solution (see no_path and stop); INVALID_ARGUMENT for
  /// a malformed request (no map, start or goal off the map, in collision, not finite).
  virtual Status plan(const PlanRequest& request, const StopCondition& stop, PlanResult& result) = 0;

  /// Re-times a given path on a map from the start speed to rest at its end, and finds its first
  /// colliding sample (section 4 of ALGORITHMS.md), with the same robot model and cost model the
  /// context plans with, so that costs are comparable.
  virtual Status evaluate(const EvaluateRequest& request, PathEvaluation& result) = 0;

  /// Repairs a reference trajectory on a map by searching a lattice aligned with it (lateral
  /// offsets at stations along it), changing only what needs changing, under the stop condition.
  /// OK with found = false when no repair exists (or the stop fired first); UNIMPLEMENTED when
  /// the search space cannot repair (the arbiter then publishes t_now); INVALID_ARGUMENT for a
  /// malformed request. The result is timed like plan()'s.
  virtual Status repair(const RepairRequest& request, const StopCondition& stop, PlanResult& result) = 0;

  /// Forgets cached per-map data; the next plan starts fresh.
  virtual void reset() = 0;
};

class SearchSpace {
 public:
  virtual ~SearchSpace() = default;
  SearchSpace() = default;
  SearchSpace(const SearchSpace&) = delete;
  SearchSpace& operator=(const SearchSpace&) = delete;

  /// The plugin type name (the `plugin:` value in a configuration).
  [[nodiscard]] virtual std::string typeName() const = 0;
  [[nodiscard]] virtual std::vector<ParameterDescription> describeParameters() const = 0;
  /// Validates and applies parameters for a robot; precomputes shared tables. May be called once.
  virtual Status configure(const RobotModel& robot, const ParameterMap& parameters) = 0;
  /// A new context for one session. FAILED_PRECONDITION before configure().
  virtual Status createContext(std::unique_ptr<SearchContext>& context) const = 0;
};

}  // namespace tseasl::plugin
