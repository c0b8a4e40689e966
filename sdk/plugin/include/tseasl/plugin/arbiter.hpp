#pragma once
// The arbiter plugin interface: one planning cycle's decision between the newly planned
// trajectory t_now and the updated (or repaired) previous one, holding t_prev between cycles.
//
// Manager / context split as for search spaces: an Arbiter is configured once per configuration
// entry; every session gets its own ArbiterContext, which owns t_prev.

#include "tseasl/plugin/parameters.hpp"
#include "tseasl/plugin/search_space.hpp"
#include "tseasl/plugin/status.hpp"

#include <memory>

namespace tseasl::plugin {

/// Which way a cycle went (the paper's flow chart, plus the variants).
enum class Route : int {
  kFirstCycle = 0,            ///< no t_prev (first cycle, new goal, or after a reset)
  kNewCheaper = 1,            ///< t_now < alpha * t_prev' (or t_prev''): orange
  kPreviousKept = 2,          ///< t_prev' kept: red
  kPreviousRepaired = 3,      ///< t_prev' collided, its repair t_prev'' kept: blue
  kNewAfterFailedRepair = 4,  ///< t_prev' collided and could not be repaired
  kNewBeyondDistance = 5,     ///< robot farther than the distance threshold from t_prev
  kNoPath = 6,                ///< nothing to publish
  kPreviousRejoined = 7,      ///< t_prev' collided, no lateral repair; t_now's detour joined back to it
  kNewUncompared = 8,         ///< t_now published without comparing (the baseline arbiter)
};
[[nodiscard]] const char* toString(Route route);

struct CycleInput {
  std::shared_ptr<const CostMap> map;
  RobotState state;
  Pose2 goal;
  std::uint64_t goal_id = 0;  ///< changes whenever the robot sends a new goal
  std::uint64_t cycle = 0;
  bool record_search_sets = false;
  MotionFilter motions;  ///< the skid-steer motions the robot can follow (PlanRequest::motions)
};

struct Decision {
  Route route = Route::kNoPath;
  double cost_now = -1.0;            ///< s; -1 when there is no t_now
  double cost_prev_updated = -1.0;   ///< s; cost(t_prev'), -1 when not computed
  double cost_prev_repaired = -1.0;  ///< s; cost(t_prev''), -1 when not computed
  double alpha = 1.0;
  double distance_to_prev = -1.0;  ///< m from the robot to t_prev, -1 without t_prev
  bool prev_evaluated = false;     ///< t_prev' was evaluated on the new map (prev_collided says how)
  bool prev_collided = false;      ///< t_prev' was infeasible on the new map; false when not evaluated
  double mhd = 0.0;                ///< m, published vs previously published (0 on the first)
  bool mhd_defined = false;        ///< false on the first cycle
  double plan_ms = 0.0;
  double update_ms = 0.0;
  double repair_ms = 0.0;
  /// Why t_prev' could not be repaired when the repair could not try (a window that holds a cusp
  /// or a turn in place); empty otherwise.
  std::string repair_note;
  /// The repair failed with an error (not "could not get round"): its status code's name
  /// ("INTERNAL", "UNIMPLEMENTED", ...) and message; empty otherwise. The route then falls back
  /// as if it could not be repaired, but the failure is reported, not hidden.
  std::string repair_error_code;
  std::string repair_error;
};

struct CycleResult {
  Trajectory selected;  ///< what the robot should follow (empty on kNoPath)
  Trajectory t_now;     ///< this cycle's plan (for drawing the difference)
  PlanResult plan;      ///< statistics of t_now's search
  Decision decision;
};

class ArbiterContext {
 public:
  virtual ~ArbiterContext() = default;
  ArbiterContext() = default;
  ArbiterContext(const ArbiterContext&) = delete;
  ArbiterContext& operator=(const ArbiterContext&) = delete;

  /// Runs one cycle with the session's search context. OK with route kNoPath when nothing can
  /// be published; an error Status only for malformed input or a failing search space.
  virtual Status runCycle(const CycleInput& input, SearchContext& search, const StopCondition& stop,
                          CycleResult& result) = 0;
  /// Forgets t_prev.
  virtual void reset() = 0;
  /// Takes `previous` as t_prev, the trajectory last published to the robot for the goal whose
  /// CycleInput::goal_id is `goal_id`: a session that resumes on another server (a failover, a
  /// drain) arbitrates its next cycle against what the robot follows instead of starting afresh.
  /// The server checks the trajectory (finite, on the map) before. An arbiter that cannot resume
  /// answers UNIMPLEMENTED (this default) and its next cycle is a first cycle.
  virtual Status resume(const Trajectory& previous, std::uint64_t goal_id) {
    (void)previous;
    (void)goal_id;
    reset();
    return {StatusCode::kUnimplemented, "this arbiter cannot resume a session"};
  }
};

class Arbiter {
 public:
  virtual ~Arbiter() = default;
  Arbiter() = default;
  Arbiter(const Arbiter&) = delete;
  Arbiter& operator=(const Arbiter&) = delete;

  [[nodiscard]] virtual std::string typeName() const = 0;
  [[nodiscard]] virtual std::vector<ParameterDescription> describeParameters() const = 0;
  virtual Status configure(const ParameterMap& parameters) = 0;
  virtual Status createContext(std::unique_ptr<ArbiterContext>& context) const = 0;
};

}  // namespace tseasl::plugin
