#include "tseasl/plugin/lattice_support.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace tseasl::plugin {

std::string describePose(const Pose2& p) {
  std::ostringstream out;
  out << "(" << p.x << ", " << p.y << ", " << p.yaw << ")";
  return out.str();
}

Status checkPlanRequest(const PlanRequest& request, const std::string& operation) {
  if (!request.map) return invalidArgument(operation + ": no map");
  if (!isFinite(request.start.pose) || !std::isfinite(request.start.speed)) {
    return invalidArgument(operation + ": start is not finite");
  }
  if (!(std::abs(request.start.speed) <= kMaxStateSpeed)) {
    return invalidArgument(operation + ": start speed " + std::to_string(request.start.speed) +
                           " m/s is beyond +-" + std::to_string(static_cast<int>(kMaxStateSpeed)) + " m/s");
  }
  if (!isFinite(request.goal)) return invalidArgument(operation + ": goal is not finite");
  if (!request.map->containsWorld(request.start.pose.x, request.start.pose.y)) {
    return invalidArgument(operation + ": start " + describePose(request.start.pose) + " is off the map");
  }
  if (!request.map->containsWorld(request.goal.x, request.goal.y)) {
    return invalidArgument(operation + ": goal " + describePose(request.goal) + " is off the map");
  }
  return Status::success();
}

Status validateConfiguration(const RobotModel& robot, const std::vector<ParameterDescription>& descriptions,
                             const ParameterMap& parameters, std::optional<ResolvedParameters>& resolved) {
  if (auto problem = robot.validate(); !problem.empty()) return invalidArgument("robot: " + problem);
  if (auto st = validateParameters(descriptions, parameters); !st.ok()) return st;
  resolved.emplace(descriptions, parameters);
  return Status::success();
}

Status checkStartAndGoalFree(const CollisionChecker& checker, const PlanRequest& request,
                             const std::string& operation) {
  // The robot may be inside its footprint padding (it may leave it); its body may not collide.
  if (checker.bodyInCollision(request.start.pose)) {
    return invalidArgument(operation + ": start " + describePose(request.start.pose) + " is in collision");
  }
  if (checker.inCollision(request.goal)) {
    return invalidArgument(operation + ": goal " + describePose(request.goal) + " is in collision");
  }
  return Status::success();
}

Status checkGoalRegion(bool has_free_cell, const Pose2& goal, const std::string& operation) {
  if (has_free_cell) return Status::success();
  return invalidArgument(operation + ": no free cell within goal_tolerance of goal " + describePose(goal));
}

Status checkEvaluateRequest(const EvaluateRequest& request, const std::string& operation) {
  if (!request.map) return invalidArgument(operation + ": no map");
  if (request.path.empty()) return invalidArgument(operation + ": empty path");
  return Status::success();
}

Status checkPrecomputeResolution(const LatticeSettings& settings) {
  const double r = settings.precompute_resolution;
  if (r <= 0.0) return Status::success();
  if (auto problem = latticeStepProblem(settings.controls.lattice_spacing, r); !problem.empty())
    return invalidArgument("precompute_resolution: " + problem);
  return Status::success();
}

Status repairOnLattice(const RepairRequest& request, const CollisionChecker& checker,
                       const StopCondition& stop, PlanResult& result) {
  const auto t0 = SteadyClock::now();
  result = PlanResult{};
  if (!request.map) return invalidArgument("repair: no map");
  if (request.reference.size() < 2) return invalidArgument("repair: the reference needs at least two points");
  if (auto problem = request.options.validate(); !problem.empty())
    return invalidArgument("repair: " + problem);
  const auto leavesMap = [&](const Trajectory& t) {
    return std::any_of(t.points.begin(), t.points.end(),
                       [&](const TrajectoryPoint& p) { return !request.map->containsWorld(p.x, p.y); });
  };
  if (leavesMap(request.reference)) return invalidArgument("repair: the reference leaves the map");
  if (leavesMap(request.detour)) return invalidArgument("repair: the detour leaves the map");
  // The standard evaluation is the gate: a repair that touches an obstacle between its own
  // samples is no repair. Of two that pass, the cheaper is kept.
  auto offer = [&](RepairOutcome& outcome, bool via_detour) {
    if (!outcome.found) return;
    PathEvaluation eval = evaluatePath(outcome.path, request.start_speed, checker);
    if (!eval.feasible() || (result.found && !(eval.cost < result.cost))) return;
    result.found = true;
    result.trajectory = std::move(eval.trajectory);
    result.cost = eval.cost;
    result.via_detour = via_detour;
  };
  RepairOutcome lattice = repairAlongReference(request.reference, checker, request.options, stop);
  recordSearch(lattice.search, 0.0, result);
  offer(lattice, false);
  std::string cannot = lattice.cannot;
  if (!request.detour.empty() && (!result.found || result.cost > request.detour_when_slower_than)) {
    RepairOutcome joined =
        rejoinFromDetour(request.reference, request.detour, checker, request.options, stop);
    offer(joined, true);
    if (!joined.cannot.empty()) cannot += (cannot.empty() ? "" : "; ") + joined.cannot;
  }
  if (!result.found) result.cannot = std::move(cannot);
  result.planning_ms = std::chrono::duration<double, std::milli>(SteadyClock::now() - t0).count();
  return Status::success();
}

void recordSearch(const SearchResult& search, double setup_ms, PlanResult& result) {
  result.stop = search.stop;
  result.no_path = search.exhausted;
  result.expansions = search.expansions;
  result.solutions = search.solutions;
  result.final_eps = search.final_eps;
  for (auto& s : result.solutions) s.time_ms += setup_ms;
  if (!result.solutions.empty()) result.first_solution_ms = result.solutions.front().time_ms;
}

Status acceptSearchPath(const Trajectory& path, double start_speed, const CollisionChecker& checker,
                        const std::string& caller, PlanResult& result) {
  PathEvaluation eval = evaluatePath(path, start_speed, checker);
  if (!eval.collision_free) {
    const auto& p = eval.trajectory.points[static_cast<std::size_t>(eval.first_collision)];
    return internalError(caller + ": the path found collides at " + describePose(p.pose()) +
                         " on the map it was planned on (a bug: the search's checks missed it)");
  }
  if (!eval.feasible()) {
    const auto& p = eval.trajectory.points[static_cast<std::size_t>(eval.first_attitude_violation)];
    return internalError(caller + ": the path found exceeds the attitude limits at " +
                         describePose(p.pose()) + " (roll " + std::to_string(toDegrees(p.roll)) +
                         " deg, pitch " + std::to_string(toDegrees(p.pitch)) +
                         " deg) on the map it was planned on (a bug: the search's checks missed it)");
  }
  result.found = true;
  result.trajectory = std::move(eval.trajectory);
  result.cost = eval.cost;
  return Status::success();
}

}  // namespace tseasl::plugin
