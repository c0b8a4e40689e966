#pragma once
// The TSEASL planning cycle (ALGORITHMS.md section 6, the paper's flow chart), shared by the
// arbiter plugins: plan t_now; on the first cycle or a new goal publish it; otherwise trim the
// previously published trajectory at the robot (progress monotonic along it), re-time it on the
// new map from the robot's speed (t_prev'), and publish t_now only if it is sufficiently cheaper
// than t_prev' (cost(t_now) < alpha * cost(t_prev')). A colliding t_prev' is repaired by the
// search space (t_prev'') and t_now is published only if cost(t_now) < alpha * cost(t_prev''), or
// when the repair fails. Variants: a distance threshold beyond which t_now is published, and alpha
// chosen from the surroundings.

#include "tseasl/plugin/arbiter.hpp"
#include "tseasl/plugin/search_space.hpp"

#include <optional>

namespace tseasl::plugin {

/// Adaptive alpha: alpha = alpha_open - (alpha_open - alpha_clutter) * clutter, where clutter in
/// [0, 1] is the lethal share of the cells within `radius` of the robot or within `corridor` of
/// the first `lookahead` metres of t_prev', divided by `full_clutter` and capped at 1.
struct AdaptiveAlpha {
  bool enabled = false;
  double alpha_open = 0.999;
  double alpha_clutter = 0.95;
  double radius = 10.0;
  double corridor = 3.0;
  double lookahead = 20.0;
  double full_clutter = 0.15;
};

struct ArbitrationOptions {
  double alpha = 0.95;
  bool always_publish_new = false;   ///< the baseline (passthrough): skip the comparison
  double distance_threshold = -1.0;  ///< m; < 0 disables the distance-threshold variant
  AdaptiveAlpha adaptive;
  double mhd_sample_step = 0.1;   ///< m between samples of the published trajectory
  RepairOptions repair;           ///< the lateral lattice of the t_prev' optimizer
  bool repair_when_free = false;  ///< also repair a collision-free t_prev' (kept if cheaper)
  /// When the lateral repair fails or would lose to t_now, join t_now's detour back to t_prev'
  /// (RepairRequest::detour).
  bool repair_rejoin_new = true;
};

/// One session's arbitration state: the previously published trajectory, the goal it was for,
/// and the robot's progress along it.
class ArbitrationCycle {
 public:
  Status run(const CycleInput& input, SearchContext& search, const StopCondition& stop,
             const ArbitrationOptions& options, CycleResult& result);
  void reset();
  /// Takes `previous` as the published trajectory for `goal_id` (ArbiterContext::resume).
  void resume(const Trajectory& previous, std::uint64_t goal_id);

 private:
  std::optional<Trajectory> previous_;
  std::uint64_t goal_id_ = 0;
  std::size_t progress_segment_ = 0;
};

/// The clutter measure of AdaptiveAlpha, in [0, 1].
[[nodiscard]] double clutterAround(const CostMap& map, const Vec2& robot, const Trajectory* reference,
                                   const AdaptiveAlpha& rule);

/// Parameter descriptions shared by the TSEASL arbiters.
[[nodiscard]] std::vector<ParameterDescription> alphaParameterDescriptions();
[[nodiscard]] std::vector<ParameterDescription> distanceThresholdParameterDescriptions();
[[nodiscard]] std::vector<ParameterDescription> adaptiveAlphaParameterDescriptions();
/// Options from resolved values of any of the description sets above (missing names keep defaults).
[[nodiscard]] ArbitrationOptions parseArbitrationOptions(const ResolvedParameters& values);

}  // namespace tseasl::plugin
