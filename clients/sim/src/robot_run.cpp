#include "tseasl/sim/robot_run.hpp"

#include "tseasl/core/evaluation.hpp"
#include "tseasl/core/homotopy.hpp"
#include "tseasl/core/render.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

namespace tseasl::sim {

// ---- the closed loop --------------------------------------------------------------------------

namespace {

std::vector<Vec2> footprintAt(const RobotModel& robot, const Pose2& p) {
  std::vector<Vec2> out;
  for (const auto& v : robot.footprint) {
    out.emplace_back(p.x + std::cos(p.yaw) * v.x() - std::sin(p.yaw) * v.y(),
                     p.y + std::sin(p.yaw) * v.x() + std::cos(p.yaw) * v.y());
  }
  return out;
}

/// The nearest pose of `t` (by distance to `p`) where the robot is clear of true obstacles and
/// within its attitude limits.
std::optional<RobotState> nearestSafePose(const World& world, const RobotModel& robot, const Trajectory& t,
                                          const Vec2& p, double clearance) {
  std::vector<std::pair<double, std::size_t>> order;
  for (std::size_t k = 0; k < t.size(); ++k) order.emplace_back((t.points[k].position() - p).norm(), k);
  std::sort(order.begin(), order.end());
  for (const auto& [d, k] : order) {
    const Pose2 pose = t.points[k].pose();
    if (world.truth().containsWorld(pose.x, pose.y) && world.clearance(robot, pose) >= clearance &&
        attitudeUse(world.attitude(robot, pose), robot) <= 1.0) {
      return RobotState{pose, 0.0};
    }
  }
  return std::nullopt;
}

/// Appends the poses from `from` (not included) to `to`, one per simulation step at `step_m`
/// metres and `step_yaw` radians a step at most; false, where it stops, at the first one in
/// collision on `known`.
bool appendMotion(const CollisionChecker& known, const Pose2& from, const Pose2& to, double step_m,
                  double step_yaw, std::vector<Pose2>& poses) {
  const double d = (to.position() - from.position()).norm();
  const double turn = normalizeAngle(to.yaw - from.yaw);
  const int n = static_cast<int>(std::ceil(std::max(d / step_m, std::abs(turn) / step_yaw)));
  for (int k = 1; k <= n; ++k) {
    const Pose2 q = k == n ? to
                           : Pose2{from.x + (to.x - from.x) * k / n, from.y + (to.y - from.y) * k / n,
                                   normalizeAngle(from.yaw + turn * k / n)};
    if (known.inCollision(q)) return false;
    poses.push_back(q);
  }
  return true;
}

}  // namespace

Recovery planRecovery(const CostMap& known_map, const RobotModel& robot, const Pose2& at, const Pose2& goal,
                      const RunOptions& o, std::vector<double>& tried, const std::vector<Pose2>& driven) {
  UnknownCellPolicy lethal_unknown;
  lethal_unknown.kind = UnknownCellPolicy::Kind::kLethal;
  const auto map = std::make_shared<const CostMap>(known_map);
  const CollisionChecker known(map, robot, lethal_unknown);
  RobotModel padded = robot;
  padded.padFootprint(o.planner_padding_m);
  const CollisionChecker known_with_clearance(map, padded, lethal_unknown);
  const double bearing = std::atan2(goal.y - at.y, goal.x - at.x);
  std::vector<std::pair<double, double>> order;  // (distance to the bearing, turn)
  for (int k = 1; k < 16; ++k) {
    const double turn = normalizeAngle(k * 2.0 * M_PI / 16.0);
    const double yaw = normalizeAngle(at.yaw + turn);
    const bool seen = std::any_of(tried.begin(), tried.end(),
                                  [&](double y) { return angleDistance(y, yaw) < M_PI / 16.0; });
    if (!seen) order.emplace_back(angleDistance(yaw, bearing), turn);
  }
  std::sort(order.begin(), order.end());
  const double step_m = o.recovery_back_up_speed * o.step_s;
  const double step_yaw = o.recovery_yaw_rate * o.step_s;
  for (const auto& [unused, turn] : order) {
    Recovery r{"turn", {}};
    const double yaw = normalizeAngle(at.yaw + turn);
    bool clear = appendMotion(known, at, {at.x, at.y, yaw}, step_m, step_yaw, r.poses);
    const int ahead = static_cast<int>(std::ceil(o.recovery_clear_ahead_m / 0.2));
    for (int k = 0; k <= ahead && clear; ++k) {
      const double a = 0.2 * k;
      clear = !known_with_clearance.inCollision({at.x + a * std::cos(yaw), at.y + a * std::sin(yaw), yaw});
    }
    if (clear) {
      tried.push_back(yaw);
      return r;
    }
  }
  // Back along the way it came (its turns in place undone too): poses it has stood in, so clear
  // unless the map has learnt otherwise, and a way out of a pocket that bends, where straight back
  // would hit a tree. It reverses at the back-up speed and turns at the recovery's yaw rate,
  // whatever the pace it came at.
  Recovery back{"back_up", {}};
  double backed = 0.0;
  Pose2 last = at;
  for (auto p = driven.rbegin(); p != driven.rend() && backed < o.recovery_back_up_m; ++p) {
    if (!appendMotion(known, last, *p, step_m, step_yaw, back.poses)) break;
    backed += (p->position() - last.position()).norm();
    ++back.retraced;
    last = *p;
  }
  if (backed >= 0.5 * o.recovery_back_up_m) return back;
  back = {"back_up", {}};
  const Pose2 behind{at.x - o.recovery_back_up_m * std::cos(at.yaw),
                     at.y - o.recovery_back_up_m * std::sin(at.yaw), at.yaw};
  if (!appendMotion(known, at, behind, step_m, step_yaw, back.poses)) return {};
  return back;
}

namespace {

/// Whether `previous`, from the robot's nearest point on, collides on `known` for the footprint
/// padded as the planner pads it (a robot inside the padding may leave it, as the arbiter allows).
bool previousBlocked(const CostMap& known, const RobotModel& robot, double padding,
                     const Trajectory& previous, const Pose2& at) {
  RobotModel padded = robot;
  padded.padFootprint(padding);
  const CollisionChecker checker(std::make_shared<const CostMap>(known), padded, UnknownCellPolicy{});
  const Trajectory ahead = previous.trimmedAt(previous.project(at));
  return !evaluatePath(ahead, 0.0, checker).collision_free;
}

}  // namespace

RunSummary runRobot(client::Client& client, World& world, const RobotModel& robot, const RobotState& start,
                    const Pose2& goal, const RunOptions& o,
                    const std::function<void(const CycleRecord&)>& on_cycle) {
  RunSummary sum;
  sum.robot_id = o.robot_id;
  sum.profile = o.profile;
  std::unique_ptr<client::Session> session;
  client::SessionOptions session_options(o.motions);
  session_options.auto_resume = true;
  if (auto st = client.tryNavigate(o.robot_id, o.profile, session, session_options); !st.ok()) {
    sum.outcome = "gave up: the server refused the session: " + st.toString();
    return sum;
  }
  RobotState state = start;
  (void)world.observe(state.pose.position());
  if (auto st = session->sendMap(world.known()); !st.ok() || !(st = session->sendGoal(goal, 1)).ok()) {
    sum.outcome = "gave up: the stream ended before the first cycle: " + st.toString();
    return sum;
  }
  PurePursuit tracker(robot);
  int no_path_run = 0;
  int lost_run = 0;  // lost cycles in a row (the stream ended while one was awaited)
  std::vector<double> recovery_headings_tried;  // since the robot last had a path
  std::vector<Pose2> driven{start.pose};        // the way it came, for backing up along it
  const auto drove = [&](const Pose2& p) {
    if (driven.size() >= 4096) driven.erase(driven.begin(), driven.begin() + 2048);
    driven.push_back(p);
  };
  bool near = false;
  bool was_spinning = false;
  Trajectory last_published;  // the guidance the robot had before this cycle's answer
  RobotState last_safe =
      start;  // where the safety driver puts the robot when its trajectory offers no safe pose
  const int steps = std::max(1, static_cast<int>(std::lround(o.cycle_period_s / o.step_s)));
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(o.cycle_period_s));
  auto next_request = std::chrono::steady_clock::now();
  for (int cycle = 1; cycle <= o.max_cycles; ++cycle) {
    if (o.real_time) {
      // A robot late by more than a period asks at once and does not make up for it later.
      std::this_thread::sleep_until(next_request);
      next_request = std::max(next_request + period, std::chrono::steady_clock::now());
    }
    CycleRecord rec;
    rec.robot_id = o.robot_id;
    rec.profile = o.profile;
    rec.cycle = cycle;
    rec.sim_time_s = sum.time_s;
    rec.pose = state.pose;
    rec.speed = state.speed;
    const auto patch = world.observe(state.pose.position());
    if (patch) rec.patch_cells = patch->width * patch->height;
    client::CycleOptions co;
    co.max_expansions = o.max_expansions;
    co.deadline_ms = o.deadline_ms;
    co.record_search_sets = o.render_search && !o.render_dir.empty();
    const auto t0 = std::chrono::steady_clock::now();
    auto out = session->cycleWith(patch ? &*patch : nullptr, state, co, std::chrono::minutes(10));
    rec.round_trip_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    rec.server = session->helloAck().server_id();  // the replica that answered (after a resume)
    Trajectory t_now, published;
    bool cycle_lost = false;
    if (!out.ok()) {
      rec.error = out.status.toString();
      rec.route = "error";
      if (const auto end = session->ended()) {
        // Gone, draining, overloaded: the next cycle resumes (auto_resume). Anything else, or
        // too many in a row, ends the run.
        cycle_lost = client::isResumable(*end) && client::isResumable(out.status);
        rec.route = "lost";
        rec.lost = true;
        ++lost_run;
        if (!cycle_lost || lost_run > o.give_up_after_lost) {
          sum.outcome = "gave up: the stream ended: " + rec.error;
          sum.records.push_back(rec);
          break;
        }
      }
      tracker.brake();
    } else {
      lost_run = 0;
      rec.resumed = out.result.resumed();
      // The stream ended while it waited and the cycle ran again after the resume: lost when
      // that took longer than a planning period (a real robot went a period without an answer).
      rec.lost = out.retried && rec.round_trip_ms > o.cycle_period_s * 1000.0;
      const auto& r = out.result;
      const auto& d = r.decision();
      rec.route = api::routeName(d.route());
      rec.cost_now = d.cost_now();
      rec.cost_prev_updated = d.cost_prev_updated();
      rec.cost_prev_repaired = d.cost_prev_repaired();
      rec.alpha = d.alpha();
      rec.distance_to_prev = d.distance_to_prev();
      rec.prev_collided = d.prev_collided();
      rec.mhd = d.mhd();
      rec.mhd_defined = d.mhd_defined();
      rec.plan_ms = d.plan_ms();
      rec.cycle_ms = r.cycle_ms();
      rec.expansions = r.search().expansions();
      rec.heuristic = r.search().heuristic_search();
      rec.context_bytes = r.search().context_bytes();
      // No path: it stops, steering along the trajectory it had, as its local planner would.
      published = api::fromMessage(r.selected());
      rec.planned_reverse_m = published.reverseLength();
      rec.planned_turns = published.turnsInPlace();
      if (published.empty()) {
        tracker.brake();
      } else {
        tracker.follow(published);
      }
      t_now = api::fromMessage(r.t_now());
      no_path_run = published.empty() ? no_path_run + 1 : 0;
      // The same questions for every profile, on the map this cycle planned on: did the new
      // obstacles force a change, and does the new guidance pass a tree on the other side?
      if (!published.empty() && !last_published.empty()) {
        rec.prev_blocked =
            previousBlocked(world.known(), robot, o.planner_padding_m, last_published, state.pose) ? 1 : 0;
        rec.side_change =
            passObstaclesOnDifferentSides(world.known(), published, last_published, robot.inscribedRadius())
                ? 1
                : 0;
      }
    }
    // After a cycle without guidance the server starts afresh (a first cycle, no MHD), and so do
    // these questions. A lost cycle changes nothing: the robot still has its guidance, and the
    // resumed session arbitrates against it.
    if (!cycle_lost) last_published = published;
    if (no_path_run == 0) recovery_headings_tried.clear();
    if (!o.render_dir.empty()) {
      char name[64];
      std::snprintf(name, sizeof name, "%s_%04d.png", o.robot_id.c_str(), cycle);
      char label[160];
      std::snprintf(label, sizeof label, "%s cycle %d  %s  mhd %.2f m", o.profile.c_str(), cycle,
                    rec.route.c_str(), rec.mhd);
      renderCycle(world, robot, state, goal, published, t_now, out.ok() ? &out.result.search() : nullptr,
                  label, std::filesystem::path(o.render_dir) / name);
    }
    if (no_path_run >= o.give_up_after_no_path) {
      sum.outcome = "gave up: no path for " + std::to_string(no_path_run) + " cycles";
      rec.interventions = sum.interventions;
      rec.near_misses = sum.near_misses;
      sum.records.push_back(rec);
      if (on_cycle) on_cycle(rec);
      break;
    }
    // Without a path and at rest: a recovery manoeuvre, which takes the time it takes.
    if (o.recovery && no_path_run > 0 && std::abs(state.speed) < 1e-3) {
      const Recovery rc =
          planRecovery(world.known(), robot, state.pose, goal, o, recovery_headings_tried, driven);
      if (!rc.poses.empty()) {
        rec.recovery = rc.kind;
        ++sum.recoveries;
        for (const Pose2& p : rc.poses) {
          if (rc.kind == "back_up") sum.distance_m += (p.position() - state.pose.position()).norm();
          state = {p, 0.0};
          sum.time_s += o.step_s;
        }
        if (rc.kind == "turn") {
          driven.insert(driven.end(), rc.poses.begin(), rc.poses.end());
        } else {
          recovery_headings_tried.clear();  // a new place: every heading is worth a try again
          // Along the way it came, that stretch is undone (`state` is where it began); straight
          // back, the way it came is lost (undoing a back-up would drive forward again).
          if (rc.retraced > 0) {
            driven.resize(driven.size() - std::min(driven.size(), rc.retraced));
            driven.push_back(state.pose);
          } else {
            driven = {state.pose};
          }
        }
      }
    }
    // Follow the answer for one period of simulated time.
    for (int k = 0; k < steps && rec.recovery.empty(); ++k) {
      const RobotState next = tracker.step(state, o.step_s);
      const double step_m = std::hypot(next.pose.x - state.pose.x, next.pose.y - state.pose.y);
      sum.distance_m += step_m;
      if (next.speed < 0.0) sum.reverse_driven_m += step_m;
      // A turn in place begins when the robot at rest starts to spin.
      const bool spinning = step_m < 1e-9 && std::abs(normalizeAngle(next.pose.yaw - state.pose.yaw)) > 1e-9;
      if (spinning && !was_spinning) ++sum.turns_driven;
      was_spinning = spinning;
      state = next;
      const Attitude attitude = world.attitude(robot, state.pose);
      if (attitude.known) {
        // Slipping downhill: sideways towards the lower side (positive roll: the left is higher).
        const double drift = o.slip_per_metre * std::sin(attitude.roll) * step_m;
        state.pose.x += drift * std::sin(state.pose.yaw);
        state.pose.y -= drift * std::cos(state.pose.yaw);
        sum.max_roll_deg = std::max(sum.max_roll_deg, toDegrees(std::abs(attitude.roll)));
        sum.max_pitch_deg = std::max(sum.max_pitch_deg, toDegrees(std::abs(attitude.pitch)));
      }
      drove(state.pose);
      sum.time_s += o.step_s;
      const bool collided = world.collides(robot, state.pose);
      const bool tipping = o.attitude_interventions && attitudeUse(attitude, robot) > 1.0;
      if (tracker.trajectory().size() >= 2) {
        sum.max_off_track_m = std::max(sum.max_off_track_m, tracker.offTrack());
      }
      const bool lost = tracker.trajectory().size() >= 2 && tracker.offTrack() > o.off_track_limit_m;
      if (collided || lost || tipping) {
        // The safety driver puts the robot back on the nearest safe pose of its trajectory.
        ++sum.interventions;
        collided ? ++sum.collisions : tipping ? ++sum.attitude : ++sum.off_track;
        if (auto safe =
                nearestSafePose(world, robot, tracker.trajectory(), state.pose.position(), o.near_miss_m)) {
          state = *safe;
        } else {
          state = {last_safe.pose, 0.0};
        }
        driven = {state.pose};
        tracker.follow({});
        near = false;
        break;
      }
      const bool now_near = world.clearance(robot, state.pose) < o.near_miss_m;
      if (!now_near && attitudeUse(attitude, robot) <= 1.0) last_safe = state;
      if (now_near && !near) ++sum.near_misses;
      near = now_near;
    }
    rec.interventions = sum.interventions;
    rec.near_misses = sum.near_misses;
    rec.recoveries = sum.recoveries;
    sum.records.push_back(rec);
    if (on_cycle) on_cycle(rec);
    sum.cycles = cycle;
    if (std::hypot(state.pose.x - goal.x, state.pose.y - goal.y) <= o.goal_tolerance_m) {
      sum.reached_goal = true;
      sum.outcome = "reached the goal";
      break;
    }
  }
  sum.cycles = static_cast<int>(sum.records.size());
  if (sum.outcome.empty()) sum.outcome = "cycle limit";
  if (auto st = session->close(); !st.ok() && sum.reached_goal) {
    // The run is over either way; a stream that ended badly after it is worth a line in the outcome.
    sum.outcome += " (the stream then ended " + st.toString() + ")";
  }
  return sum;
}

void renderCycle(const World& world, const RobotModel& robot, const RobotState& state, const Pose2& goal,
                 const Trajectory& selected, const Trajectory& t_now, const v1::SearchStats* search,
                 const std::string& label, const std::filesystem::path& png) {
  const CostMap& known = world.known();
  const int scale = std::max(1, 800 / std::max(known.width(), known.height()));
  MapCanvas canvas(known, robot.inscribedRadius(), scale);
  // The true obstacles the robot has not seen yet, faint.
  std::vector<Vec2> hidden;
  for (int j = 0; j < known.height(); ++j) {
    for (int i = 0; i < known.width(); ++i) {
      if (known.at(i, j) == cost::kUnknown && world.truth().at(i, j) == cost::kLethal) {
        hidden.push_back(known.cellCenter(i, j));
      }
    }
  }
  canvas.drawPoints(hidden, Rgb{185, 185, 200}, 0);
  if (search != nullptr) {
    // The wire carries node positions as flat x, y pairs.
    const auto points = [](const auto& xy) {
      std::vector<Vec2> out;
      for (int k = 0; k + 1 < xy.size(); k += 2) {
        out.emplace_back(xy.Get(k), xy.Get(k + 1));
      }
      return out;
    };
    canvas.drawPoints(points(search->closed_nodes()), colors::kBlue, 1);
    canvas.drawPoints(points(search->open_nodes()), colors::kRed, 1);
  }
  if (!t_now.empty()) canvas.drawTrajectory(t_now, colors::kGreen, 2);
  if (!selected.empty()) canvas.drawTrajectory(selected, colors::kBlack, 2);
  canvas.drawCircle(state.pose.position(), world.sensorRange(), Rgb{120, 120, 220}, 1);
  canvas.drawPolygon(footprintAt(robot, state.pose), colors::kGreen, 2);
  canvas.drawPolygon(footprintAt(robot, goal), colors::kOrange, 2);
  canvas.drawText(label, 8, 18, colors::kBlack, 0.5);
  canvas.save(png);
}

}  // namespace tseasl::sim
