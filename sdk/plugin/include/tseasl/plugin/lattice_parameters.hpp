#pragma once
// Parameters every lattice search space shares (lattice geometry, ARA*'s schedule, budgets, goal
// region, unknown cells), described once so that plugins declare and parse them the same way.

#include "tseasl/core/ara_star.hpp"
#include "tseasl/core/costmap.hpp"
#include "tseasl/core/lattice.hpp"
#include "tseasl/core/lattice_search.hpp"
#include "tseasl/core/robot_model.hpp"
#include "tseasl/plugin/parameters.hpp"

#include <chrono>
#include <cstdint>
#include <vector>

namespace tseasl::plugin {

struct LatticeSettings {
  ControlSetOptions controls;
  SearchOptions search;
  double time_budget_ms = 1000.0;
  std::uint64_t max_expansions = 0;  ///< 0: no cap
  double goal_tolerance = 1.0;
  double goal_heading_tolerance = 3.1416;
  UnknownCellPolicy unknown;
  bool admissible_heuristic = true;
  bool straight_line_heuristic = true;  ///< TimeHeuristic::setStraightLine
  bool reuse_heuristic = true;          ///< TimeHeuristic::setReuse
  /// Keep edges' collision results across plans (EdgeCheckCache; a search space that uses it
  /// declares and parses its parameter).
  bool reuse_edge_checks = true;
  double precompute_resolution = 0.2;  ///< 0: none

  /// The caller's stop condition tightened by the time budget and the expansion cap.
  [[nodiscard]] StopCondition stopFor(const StopCondition& caller) const;
  /// The goal region around `goal` by goal_tolerance and goal_heading_tolerance.
  [[nodiscard]] GoalRegion goalRegion(const Pose2& goal) const {
    return {goal, goal_tolerance, goal_heading_tolerance};
  }
};

/// Descriptions of the shared lattice parameters.
[[nodiscard]] std::vector<ParameterDescription> latticeParameterDescriptions();
/// Parses validated values (ResolvedParameters over latticeParameterDescriptions() and any
/// plugin-specific ones). The robot provides the turning radius and whether the control set
/// holds reverse motions and turns in place. Error when inconsistent.
[[nodiscard]] LatticeSettings parseLatticeSettings(const ResolvedParameters& values, const RobotModel& robot);

}  // namespace tseasl::plugin
