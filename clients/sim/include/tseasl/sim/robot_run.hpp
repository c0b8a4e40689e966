#pragma once
// One simulated robot in closed loop with the planning server: every cycle (1 s of simulated
// time by default) it senses, sends the changed block of its map and its state, asks for a
// cycle, and follows the answer with a pure-pursuit tracker within the robot's limits.
// Simulated time waits for the answer, so results do not depend on the machine's speed.

#include "tseasl/client/client.hpp"
#include "tseasl/core/pure_pursuit.hpp"
#include "tseasl/sim/world.hpp"

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace tseasl::sim {

struct RunOptions {
  std::string robot_id = "sim";
  std::string profile = "default";
  double cycle_period_s = 1.0;
  double step_s = 0.05;
  /// Request cycles at most once per cycle_period_s of wall time, as a real robot does, instead
  /// of back to back (the simulated time still advances a period per cycle).
  bool real_time = false;
  int max_cycles = 400;
  double goal_tolerance_m = 1.5;
  std::uint64_t max_expansions = 0;  ///< per cycle; 0 = none (the experiment sets a cap)
  double deadline_ms = 0.0;          ///< per cycle; 0 = the search space's own budget
  double off_track_limit_m = 2.0;    ///< farther than this from its trajectory: an intervention
  double near_miss_m = 0.3;          ///< closer than this to a true obstacle: a near miss
  int give_up_after_no_path = 15;    ///< consecutive cycles without a path before giving up
  /// The motions the simulated Warthog follows, declared in its hello: planned turns in place and
  /// reverse stretches. {false, false} makes it an older, forward-only robot.
  MotionFilter motions{true, true};
  /// A last resort: when the server finds no path and the robot stands still, turn in place or
  /// back up before the next cycle (the recoveries of Nav2's behaviour tree), without guidance.
  bool recovery = true;
  double recovery_yaw_rate = 1.0;       ///< rad/s while turning in place
  double recovery_back_up_m = 1.0;      ///< how far it backs up when no turn is clear
  double recovery_back_up_speed = 0.5;  ///< m/s while backing up
  double recovery_clear_ahead_m = 3.0;  ///< straight ahead that must be clear after a turn
  /// The footprint padding (m) the server plans with (the profiles' footprint_padding). A recovery
  /// turn must end this clear of known obstacles, and straight ahead of it, since a plan from a
  /// robot that stands closer to a tree grazes it; prev_blocked checks the guidance with it.
  double planner_padding_m = 0.1;
  /// On a world with elevation, the robot slips downhill on side slopes: it drifts sideways, to
  /// its lower side, by slip_per_metre x sin(roll) for each metre it drives (0.3: 8 cm per metre
  /// at 15 degrees of roll), as wheels on loose ground do; the tracker sees it off its trajectory
  /// and steers back. 0 turns it off.
  double slip_per_metre = 0.3;
  /// The safety driver also intervenes when the true roll or pitch exceeds the robot's limits
  /// (counted apart from collisions, as attitude interventions).
  bool attitude_interventions = true;
  /// After a stream ends for a reason worth retrying (a server gone, draining), the session
  /// resumes on the same or another of the client's addresses with the trajectory it follows
  /// and the cycle that was waiting runs again there (client::SessionOptions::auto_resume).
  /// When that fails the cycle is lost and the robot brakes; it gives up after this many lost
  /// cycles in a row.
  int give_up_after_lost = 5;
  std::string render_dir;      ///< a PNG per cycle when set
  bool render_search = false;  ///< draw open and closed nodes too
};

struct CycleRecord {
  std::string robot_id;
  std::string profile;
  int cycle = 0;
  double sim_time_s = 0.0;
  Pose2 pose;
  double speed = 0.0;
  std::string route;
  double cost_now = -1.0;
  double cost_prev_updated = -1.0;
  double cost_prev_repaired = -1.0;
  double alpha = 0.0;
  double distance_to_prev = -1.0;
  bool prev_collided = false;
  double mhd = 0.0;
  bool mhd_defined = false;
  double plan_ms = 0.0;
  double cycle_ms = 0.0;
  double round_trip_ms = 0.0;
  std::uint64_t expansions = 0;
  std::string heuristic;            ///< how the plan's heuristic search began (new, kept, repaired)
  std::uint64_t context_bytes = 0;  ///< what the server's planner keeps for this session
  int patch_cells = 0;
  int interventions = 0;  ///< so far in the run
  int near_misses = 0;    ///< so far in the run
  std::string recovery;   ///< what the robot did for want of a path: "turn", "back_up" or ""
  int recoveries = 0;     ///< so far in the run
  /// The planned manoeuvres in the guidance it follows this cycle: metres in reverse and turns in
  /// place (0 when it drives forward only).
  double planned_reverse_m = 0.0;
  int planned_turns = 0;
  std::string error;  ///< a failed cycle's status
  // Measured by the sim, alike for every profile, when the robot had guidance and gets new
  // guidance (-1 otherwise):
  int prev_blocked = -1;  ///< 1: the guidance it had collides, from where it is, on this cycle's map
  int side_change = -1;   ///< 1: the new guidance passes a known obstacle on the other side
  std::string server;     ///< HelloAck.server_id of the replica that answered (or last served)
  bool resumed = false;   ///< the first cycle of a resumed session (CycleResult.resumed)
  /// No answer within the planning period: the stream ended while the cycle was awaited and
  /// the resume failed (route "lost"), or the retried cycle's answer came later than a period.
  bool lost = false;
};

struct RunSummary {
  std::string robot_id;
  std::string profile;
  bool reached_goal = false;
  std::string outcome;  ///< "reached the goal", "gave up: ...", "cycle limit"
  int cycles = 0;
  int interventions = 0;
  int collisions = 0;
  int off_track = 0;
  int attitude = 0;  ///< interventions for a true roll or pitch beyond the limits
  /// The largest true |roll| and |pitch| (degrees) driven, and the largest distance (m) to the
  /// trajectory the robot followed, measured each step (the slip shows here).
  double max_roll_deg = 0.0;
  double max_pitch_deg = 0.0;
  double max_off_track_m = 0.0;
  int near_misses = 0;
  int recoveries = 0;  ///< last-resort manoeuvres without guidance
  /// Manoeuvres the robot drove as planned: metres in reverse and turns in place (started).
  double reverse_driven_m = 0.0;
  int turns_driven = 0;
  double distance_m = 0.0;
  double time_s = 0.0;
  std::vector<CycleRecord> records;
};

/// A recovery for a robot the server finds no path for, standing still: the poses it passes
/// through, one per simulation step (none: nothing is clear).
struct Recovery {
  std::string kind;          ///< "turn" or "back_up"
  std::vector<Pose2> poses;  ///< from where it stands to where it ends
  std::size_t retraced = 0;  ///< poses of `driven` a back-up undid, counted from its last
};

/// Turns in place to the heading (of 16) nearest the goal's bearing that it can turn to without
/// touching an obstacle on its own map (unknown cells count as obstacles) and that leaves the
/// footprint `planner_padding_m` clear of them where the turn ends and `recovery_clear_ahead_m`
/// straight ahead, skipping headings in `tried` (and adding the one it picks); if no turn is clear,
/// backs up `recovery_back_up_m` along `driven`, the way it came (oldest first, ending where it
/// stands), or straight back where that way is blocked or shorter than half of it.
[[nodiscard]] Recovery planRecovery(const CostMap& known, const RobotModel& robot, const Pose2& at,
                                    const Pose2& goal, const RunOptions& options, std::vector<double>& tried,
                                    const std::vector<Pose2>& driven);

/// Drives one robot from `start` to `goal` through `world`, over its own session on `client`.
/// `on_cycle` (optional) sees every record as it is made.
[[nodiscard]] RunSummary runRobot(client::Client& client, World& world, const RobotModel& robot,
                                  const RobotState& start, const Pose2& goal, const RunOptions& options,
                                  const std::function<void(const CycleRecord&)>& on_cycle = {});

/// The picture of one cycle in the paper's style (see the sim's README).
void renderCycle(const World& world, const RobotModel& robot, const RobotState& state, const Pose2& goal,
                 const Trajectory& selected, const Trajectory& t_now, const v1::SearchStats* search,
                 const std::string& label, const std::filesystem::path& png);

}  // namespace tseasl::sim
