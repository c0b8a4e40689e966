#include "tseasl/plugin/lattice_parameters.hpp"

#include "tseasl/core/error.hpp"

#include <numbers>

namespace tseasl::plugin {

std::vector<ParameterDescription> latticeParameterDescriptions() {
  using T = ParameterType;
  return {
      {"lattice_spacing",
       T::kDouble,
       1.0,
       "metres between lattice points; a whole number of map cells",
       0.05,
       20.0,
       {}},
      {"max_primitive_length", T::kDouble, 5.0, "longest motion primitive (m)", 0.1, 50.0, {}},
      {"max_heading_change",
       T::kInt,
       std::int64_t{2},
       "end heading of a primitive within +- this many heading bins",
       1.0,
       4.0,
       {}},
      {"pruning_factor",
       T::kDouble,
       1.05,
       "drop a primitive that shorter ones reproduce within this factor of its length",
       1.0,
       2.0,
       {}},
      {"turn_in_place_max_bins",
       T::kInt,
       std::int64_t{8},
       "turns in place (when the robot model allows them) to the headings up to this many bins either way "
       "(8: all 16)",
       1.0,
       8.0,
       {}},
      {"reverse_max_length",
       T::kDouble,
       5.0,
       "reverse motions (when the robot model allows them): the reverse versions of the forward primitives "
       "up "
       "to this length (m)",
       0.0,
       50.0,
       {}},
      {"eps_initial", T::kDouble, 3.0, "ARA*'s first heuristic inflation", 1.0, 100.0, {}},
      {"eps_step", T::kDouble, 0.5, "how much ARA* lowers eps after each solution", 0.01, 100.0, {}},
      {"eps_final", T::kDouble, 1.0, "ARA* stops after the solution at this eps", 1.0, 100.0, {}},
      {"reopen_at_final",
       T::kBool,
       true,
       "in ARA*'s last (eps = 1) iteration, reopen improved closed states: optimal on graphs with fixed edge "
       "costs",
       {},
       {},
       {}},
      {"time_budget_ms",
       T::kDouble,
       1000.0,
       "planning time budget per plan (ms); the caller's deadline may be earlier",
       1.0,
       3.6e6,
       {}},
      {"max_expansions",
       T::kInt,
       std::int64_t{0},
       "cap on expansions per plan, 0 for none (for reproducible experiments)",
       0.0,
       1e12,
       {}},
      {"goal_tolerance", T::kDouble, 1.0, "goal region radius (m)", 0.0, 100.0, {}},
      {"goal_heading_tolerance",
       T::kDouble,
       3.1416,
       "goal heading tolerance (rad); pi or more ignores the heading",
       0.0,
       3.1416,
       {}},
      {"unknown_policy",
       T::kString,
       std::string("cost"),
       "unknown cells: 'cost' (plan through them with unknown_cost) or 'lethal'",
       {},
       {},
       {"cost", "lethal"}},
      {"unknown_cost",
       T::kInt,
       std::int64_t{0},
       "cost (0-252) unknown cells are planned with under the 'cost' policy",
       0.0,
       252.0,
       {}},
      {"precompute_resolution",
       T::kDouble,
       0.2,
       "map resolution (m/cell) whose swaths are built at configure time; others are built on first use; 0 "
       "builds none ahead",
       0.0,
       10.0,
       {}},
      {"admissible_heuristic",
       T::kBool,
       true,
       "scale the 8-connected grid heuristic by 1/1.0824 so it never overestimates",
       {},
       {},
       {}},
      {"straight_line_heuristic",
       T::kBool,
       true,
       "take the straight line to the goal region at the fastest terrain speed where it is more than "
       "the grid heuristic (both never overestimate; in the open the scaled grid steps undercut it by "
       "up to 7.6 %)",
       {},
       {},
       {}},
      {"reuse_heuristic",
       T::kBool,
       true,
       "continue the last plan's heuristic search when the goal and the grid are the same, repaired "
       "where the map changed (the same values, hence the same plans; off: a new search every plan)",
       {},
       {},
       {}},
  };
}

LatticeSettings parseLatticeSettings(const ResolvedParameters& v, const RobotModel& robot) {
  LatticeSettings s;
  s.controls.lattice_spacing = v.getDouble("lattice_spacing");
  s.controls.max_length = v.getDouble("max_primitive_length");
  s.controls.max_heading_change = static_cast<int>(v.getInt("max_heading_change"));
  s.controls.pruning_factor = v.getDouble("pruning_factor");
  s.controls.min_turning_radius = robot.min_turning_radius;
  s.controls.reverse = robot.reverse.enabled;
  s.controls.reverse_max_length = v.getDouble("reverse_max_length");
  s.controls.turn_in_place = robot.turn_in_place;
  s.controls.turn_max_bins = static_cast<int>(v.getInt("turn_in_place_max_bins"));
  if (auto problem = s.controls.validate(); !problem.empty()) throw Error(problem);
  s.search.eps_initial = v.getDouble("eps_initial");
  s.search.eps_step = v.getDouble("eps_step");
  s.search.eps_final = v.getDouble("eps_final");
  s.search.reopen_at_final = v.getBool("reopen_at_final");
  if (s.search.eps_final > s.search.eps_initial) {
    throw Error("eps_final (" + std::to_string(s.search.eps_final) + ") must not exceed eps_initial (" +
                std::to_string(s.search.eps_initial) + ")");
  }
  s.time_budget_ms = v.getDouble("time_budget_ms");
  s.max_expansions = static_cast<std::uint64_t>(v.getInt("max_expansions"));
  s.goal_tolerance = v.getDouble("goal_tolerance");
  s.goal_heading_tolerance = v.getDouble("goal_heading_tolerance");
  s.unknown.kind = *UnknownCellPolicy::parseKind(v.getString("unknown_policy"));
  s.unknown.cost = static_cast<std::uint8_t>(v.getInt("unknown_cost"));
  s.admissible_heuristic = v.getBool("admissible_heuristic");
  s.straight_line_heuristic = v.getBool("straight_line_heuristic");
  s.reuse_heuristic = v.getBool("reuse_heuristic");
  s.precompute_resolution = v.getDouble("precompute_resolution");
  return s;
}

StopCondition LatticeSettings::stopFor(const StopCondition& caller) const {
  StopCondition s =
      caller.tightenedBy(std::chrono::microseconds(static_cast<std::int64_t>(time_budget_ms * 1000.0)));
  if (max_expansions > 0) s.max_expansions = std::min(s.max_expansions, max_expansions);
  return s;
}

}  // namespace tseasl::plugin
