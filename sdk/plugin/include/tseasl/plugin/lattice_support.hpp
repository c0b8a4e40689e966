#pragma once
// What every lattice search space does the same way: request checks before searching, and
// copying ARA*'s outcome into the plan result.

#include "tseasl/plugin/lattice_parameters.hpp"
#include "tseasl/plugin/search_space.hpp"

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

namespace tseasl::plugin {

/// Read-only tables built once per map resolution (motion tables, edge libraries) and shared by
/// every context of a search space: built on first use under a lock, never changed afterwards.
template <class T>
class PerResolution {
 public:
  explicit PerResolution(std::function<std::shared_ptr<const T>(double)> build) : build_(std::move(build)) {}
  [[nodiscard]] std::shared_ptr<const T> get(double resolution) const {
    std::lock_guard lock(mutex_);
    auto& slot = tables_[resolution];
    if (!slot) slot = build_(resolution);
    return slot;
  }

 private:
  std::function<std::shared_ptr<const T>(double)> build_;
  mutable std::mutex mutex_;
  mutable std::map<double, std::shared_ptr<const T>> tables_;
};

/// The first steps of every search space's configure(): the robot model is usable and the
/// parameters are valid against the descriptions. On success `resolved` holds the values.
[[nodiscard]] Status validateConfiguration(const RobotModel& robot,
                                           const std::vector<ParameterDescription>& descriptions,
                                           const ParameterMap& parameters,
                                           std::optional<ResolvedParameters>& resolved);

/// "(x, y, yaw)".
[[nodiscard]] std::string describePose(const Pose2& pose);

/// INVALID_ARGUMENT naming the problem when the request has no map, a start or goal that is not
/// finite, or a start or goal off the map; OK otherwise. `operation` prefixes the message.
[[nodiscard]] Status checkPlanRequest(const PlanRequest& request, const std::string& operation);

/// INVALID_ARGUMENT when the start's or the goal's footprint collides on the checker's map.
[[nodiscard]] Status checkStartAndGoalFree(const CollisionChecker& checker, const PlanRequest& request,
                                           const std::string& operation);

/// INVALID_ARGUMENT when the goal region has no free cell (the heuristic found no source).
[[nodiscard]] Status checkGoalRegion(bool has_free_cell, const Pose2& goal, const std::string& operation);

/// INVALID_ARGUMENT when an evaluate request has no map or an empty path.
[[nodiscard]] Status checkEvaluateRequest(const EvaluateRequest& request, const std::string& operation);

/// INVALID_ARGUMENT when precompute_resolution is set and the lattice spacing is not a whole
/// number of cells at it.
[[nodiscard]] Status checkPrecomputeResolution(const LatticeSettings& settings);

/// The repair every lattice search space offers: checks the request, runs repairAlongReference
/// on the checker's map and re-times the result from the start speed with the full profile.
[[nodiscard]] Status repairOnLattice(const RepairRequest& request, const CollisionChecker& checker,
                                     const StopCondition& stop, PlanResult& result);

/// Copies ARA*'s outcome into the result: stop reason, exhaustion, expansions, the anytime
/// solutions (their times shifted by the setup time before the search) and the proven bound.
void recordSearch(const SearchResult& search, double setup_ms, PlanResult& result);

}  // namespace tseasl::plugin
