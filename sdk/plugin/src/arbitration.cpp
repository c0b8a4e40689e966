#include "tseasl/plugin/arbitration.hpp"

#include "tseasl/core/mhd.hpp"

#include <algorithm>
#include <cmath>

namespace tseasl::plugin {

namespace {
double msSince(SteadyClock::time_point t) {
  return std::chrono::duration<double, std::milli>(SteadyClock::now() - t).count();
}
}  // namespace

double clutterAround(const CostMap& map, const Vec2& robot, const Trajectory* reference,
                     const AdaptiveAlpha& rule) {
  const double r = map.resolution();
  std::size_t lethal = 0;
  std::size_t total = 0;
  auto count = [&](const Vec2& centre, double radius) {
    const CellIndex lo = map.worldToCell(centre.x() - radius, centre.y() - radius);
    const CellIndex hi = map.worldToCell(centre.x() + radius, centre.y() + radius);
    const int stride = std::max(1, static_cast<int>(std::lround(0.4 / r)));  // ~0.4 m sampling
    for (int j = std::max(0, lo.j); j <= std::min(map.height() - 1, hi.j); j += stride) {
      for (int i = std::max(0, lo.i); i <= std::min(map.width() - 1, hi.i); i += stride) {
        if ((map.cellCenter(i, j) - centre).norm() > radius) continue;
        ++total;
        lethal += map.at(i, j) == cost::kLethal ? 1U : 0U;
      }
    }
  };
  count(robot, rule.radius);
  if (reference != nullptr) {
    for (double s = 0.0; s <= std::min(rule.lookahead, reference->length()); s += rule.corridor) {
      count(reference->interpolateAtArcLength(s).position(), rule.corridor);
    }
  }
  if (total == 0) return 0.0;
  return std::min(1.0, static_cast<double>(lethal) / static_cast<double>(total) / rule.full_clutter);
}

void ArbitrationCycle::reset() {
  previous_.reset();
  goal_id_ = 0;
  progress_segment_ = 0;
}

void ArbitrationCycle::resume(const Trajectory& previous, std::uint64_t goal_id) {
  previous_ = previous;
  goal_id_ = goal_id;
  progress_segment_ = 0;
}

Status ArbitrationCycle::run(const CycleInput& input, SearchContext& search, const StopCondition& stop,
                             const ArbitrationOptions& options, CycleResult& result) {
  result = CycleResult{};
  Decision& d = result.decision;
  d.alpha = options.alpha;

  // 1. t_now.
  auto t0 = SteadyClock::now();
  if (auto st = search.plan({input.map, input.state, input.goal, input.record_search_sets, input.motions},
                            stop, result.plan);
      !st.ok()) {
    return st;
  }
  d.plan_ms = msSince(t0);
  const bool have_now = result.plan.found;
  if (have_now) {
    result.t_now = result.plan.trajectory;
    d.cost_now = result.plan.cost;
  }

  const bool new_goal = !previous_ || input.goal_id != goal_id_;
  goal_id_ = input.goal_id;
  std::optional<Trajectory> candidate;  // t_prev' when it may be published
  if (new_goal) {
    previous_.reset();
    progress_segment_ = 0;
    d.route = have_now ? Route::kFirstCycle : Route::kNoPath;
  } else if (options.always_publish_new) {
    d.route = have_now ? Route::kNewUncompared : Route::kNoPath;
  } else {
    // 2. t_prev': trim at the robot's projection (searched forward from the last progress) and
    // re-time on the new map from the robot's speed.
    t0 = SteadyClock::now();
    const Trajectory& prev = *previous_;
    const auto proj = prev.project(input.state.pose, progress_segment_);
    progress_segment_ = proj.segment;
    d.distance_to_prev = proj.distance;
    const Trajectory trimmed = prev.trimmedAt(proj);
    PathEvaluation updated;
    if (trimmed.size() >= 2) {
      if (auto st = search.evaluate({input.map, trimmed, input.state.speed}, updated); !st.ok()) return st;
    } else {
      updated.collision_free = false;  // nothing left to follow
    }
    d.update_ms = msSince(t0);
    // Infeasible: it collides, or on a terrain-aware search space exceeds the attitude limits.
    d.prev_evaluated = true;
    d.prev_collided = !updated.feasible();
    if (updated.feasible()) d.cost_prev_updated = updated.cost;
    if (options.adaptive.enabled) {
      d.alpha = options.adaptive.alpha_open -
                (options.adaptive.alpha_open - options.adaptive.alpha_clutter) *
                    clutterAround(*input.map, input.state.pose.position(), &trimmed, options.adaptive);
    }
    // 3. The decision (t_prev'' = the repair of t_prev', when it collides or when asked to).
    // `detour`: offer t_now, for the repair to join back to t_prev' when its lateral lattice fails
    // or finds only a repair that would lose to t_now.
    auto repair = [&](bool detour) -> std::optional<PlanResult> {
      const auto tr = SteadyClock::now();
      PlanResult repaired;
      RepairRequest request;
      request.map = input.map;
      request.reference = trimmed;
      request.start_speed = input.state.speed;
      request.options = options.repair;
      if (detour && have_now && options.repair_rejoin_new) {
        request.detour = result.t_now;
        request.detour_when_slower_than = d.cost_now / d.alpha;  // it would lose to t_now
      }
      const Status st = search.repair(request, stop, repaired);
      d.repair_ms += msSince(tr);
      if (st.ok() && !repaired.found) d.repair_note = repaired.cannot;
      if (!st.ok()) {
        d.repair_error_code = toString(st.code);
        d.repair_error = st.message;
      }
      if (!st.ok() || !repaired.found) return std::nullopt;  // UNIMPLEMENTED falls back to t_now
      d.cost_prev_repaired = repaired.cost;
      return repaired;
    };
    if (options.distance_threshold >= 0.0 && proj.distance > options.distance_threshold && have_now) {
      d.route = Route::kNewBeyondDistance;
    } else if (updated.feasible()) {
      Route keep = Route::kPreviousKept;
      double keep_cost = d.cost_prev_updated;
      candidate = std::move(updated.trajectory);
      if (options.repair_when_free) {
        if (auto repaired = repair(false); repaired && repaired->cost < keep_cost) {
          keep = Route::kPreviousRepaired;
          keep_cost = repaired->cost;
          candidate = std::move(repaired->trajectory);
        }
      }
      if (have_now && d.cost_now < d.alpha * keep_cost) {
        d.route = Route::kNewCheaper;
        candidate.reset();
      } else {
        d.route = keep;
      }
    } else if (auto repaired = repair(true)) {
      if (have_now && d.cost_now < d.alpha * repaired->cost) {
        d.route = Route::kNewCheaper;
      } else {
        d.route = repaired->via_detour ? Route::kPreviousRejoined : Route::kPreviousRepaired;
        candidate = std::move(repaired->trajectory);
      }
    } else {
      d.route = have_now ? Route::kNewAfterFailedRepair : Route::kNoPath;
    }
  }

  // 4. Publish, measure stability, remember.
  if (d.route == Route::kNoPath) {
    previous_.reset();
    progress_segment_ = 0;
    return Status::success();
  }
  result.selected = candidate ? std::move(*candidate) : result.t_now;
  if (previous_) {
    d.mhd = directedMhd(result.selected, *previous_, options.mhd_sample_step);
    d.mhd_defined = true;
  }
  previous_ = result.selected;
  progress_segment_ = 0;
  return Status::success();
}

std::vector<ParameterDescription> alphaParameterDescriptions() {
  using T = ParameterType;
  return {
      {"alpha",
       T::kDouble,
       0.95,
       "publish t_now only if cost(t_now) < alpha * cost(t_prev'); 1 = publish any cheaper t_now",
       0.0,
       1.0,
       {}},
      {"mhd_sample_step",
       T::kDouble,
       0.1,
       "metres between samples of the published trajectory for the MHD",
       0.01,
       5.0,
       {}},
      {"repair_when_free",
       T::kBool,
       false,
       "also repair a collision-free t_prev' and keep the repair when cheaper (the paper: off)",
       {},
       {},
       {}},
      {"repair_rejoin_new",
       T::kBool,
       true,
       "when the lateral repair fails or would lose to t_now, join t_now's way round back to t_prev' "
       "(false: the paper's rule)",
       {},
       {},
       {}},
      {"repair_detour_rejoin_distance",
       T::kDouble,
       30.0,
       "metres past t_prev''s last collision within which t_now's way round may rejoin it",
       0.0,
       500.0,
       {}},
      {"repair_station_spacing", T::kDouble, 2.0, "metres between the repair's stations", 0.2, 50.0, {}},
      {"repair_lateral_range", T::kDouble, 3.0, "largest lateral offset (m) either side", 0.0, 50.0, {}},
      {"repair_lateral_step", T::kDouble, 0.25, "metres between lateral offsets", 0.02, 10.0, {}},
      {"repair_deviation_weight",
       T::kDouble,
       0.1,
       "s per m of offset per m travelled (keeps unaffected parts in place)",
       0.0,
       10.0,
       {}},
      {"repair_approach_distance",
       T::kDouble,
       12.0,
       "metres before t_prev''s first collision from which the repair may leave it; what comes before is "
       "kept",
       0.0,
       500.0,
       {}},
      {"repair_rejoin_distance",
       T::kDouble,
       10.0,
       "metres past the last collision by which the repair is back on t_prev'; the rest of t_prev' is kept "
       "as it is",
       0.0,
       500.0,
       {}},
  };
}

std::vector<ParameterDescription> distanceThresholdParameterDescriptions() {
  auto d = alphaParameterDescriptions();
  d.push_back({"distance_threshold",
               ParameterType::kDouble,
               2.0,
               "publish t_now when the robot is farther than this (m) from t_prev",
               0.0,
               1000.0,
               {}});
  return d;
}

std::vector<ParameterDescription> adaptiveAlphaParameterDescriptions() {
  using T = ParameterType;
  auto d = distanceThresholdParameterDescriptions();
  d.erase(d.begin());  // alpha itself is chosen each cycle
  d.push_back({"alpha_open",
               T::kDouble,
               0.999,
               "alpha in the open (no obstacle near the robot or t_prev')",
               0.0,
               1.0,
               {}});
  d.push_back({"alpha_clutter", T::kDouble, 0.95, "alpha at full clutter", 0.0, 1.0, {}});
  d.push_back({"clutter_radius",
               T::kDouble,
               10.0,
               "radius (m) around the robot whose cells are counted",
               0.5,
               100.0,
               {}});
  d.push_back({"clutter_corridor",
               T::kDouble,
               3.0,
               "half-width (m) of the corridor along t_prev' whose cells are counted",
               0.5,
               50.0,
               {}});
  d.push_back({"clutter_lookahead",
               T::kDouble,
               20.0,
               "metres of t_prev' ahead of the robot whose corridor is counted",
               0.0,
               500.0,
               {}});
  d.push_back({"full_clutter",
               T::kDouble,
               0.15,
               "lethal share of the counted cells that counts as full clutter",
               0.01,
               1.0,
               {}});
  return d;
}

ArbitrationOptions parseArbitrationOptions(const ResolvedParameters& v) {
  ArbitrationOptions o;
  const auto& values = v.values();
  auto get = [&](const char* name, double fallback) {
    const auto it = values.find(name);
    return it == values.end() ? fallback : std::get<double>(it->second);
  };
  o.alpha = get("alpha", o.alpha);
  o.mhd_sample_step = get("mhd_sample_step", o.mhd_sample_step);
  o.distance_threshold = get("distance_threshold", -1.0);
  o.repair.station_spacing = get("repair_station_spacing", o.repair.station_spacing);
  o.repair.lateral_range = get("repair_lateral_range", o.repair.lateral_range);
  o.repair.lateral_step = get("repair_lateral_step", o.repair.lateral_step);
  o.repair.deviation_weight = get("repair_deviation_weight", o.repair.deviation_weight);
  o.repair.rejoin_distance = get("repair_rejoin_distance", o.repair.rejoin_distance);
  o.repair.approach_distance = get("repair_approach_distance", o.repair.approach_distance);
  o.repair.detour_rejoin_distance = get("repair_detour_rejoin_distance", o.repair.detour_rejoin_distance);
  auto getBool = [&](const char* name, bool fallback) {
    const auto it = values.find(name);
    return it == values.end() ? fallback : std::get<bool>(it->second);
  };
  o.repair_when_free = getBool("repair_when_free", o.repair_when_free);
  o.repair_rejoin_new = getBool("repair_rejoin_new", o.repair_rejoin_new);
  if (values.contains("alpha_open")) {
    o.adaptive.enabled = true;
    o.adaptive.alpha_open = get("alpha_open", o.adaptive.alpha_open);
    o.adaptive.alpha_clutter = get("alpha_clutter", o.adaptive.alpha_clutter);
    o.adaptive.radius = get("clutter_radius", o.adaptive.radius);
    o.adaptive.corridor = get("clutter_corridor", o.adaptive.corridor);
    o.adaptive.lookahead = get("clutter_lookahead", o.adaptive.lookahead);
    o.adaptive.full_clutter = get("full_clutter", o.adaptive.full_clutter);
  }
  return o;
}

}  // namespace tseasl::plugin
