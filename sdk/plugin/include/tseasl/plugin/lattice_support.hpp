#pragma once
// What every lattice search space does the same way: request checks before searching, and
// copying ARA*'s outcome into the plan result.

#include "tseasl/core/edge_check_cache.hpp"
#include "tseasl/core/lattice_search.hpp"
#include "tseasl/plugin/lattice_parameters.hpp"
#include "tseasl/plugin/search_space.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

namespace tseasl::plugin {

/// Read-only tables built per map resolution (motion tables, edge libraries) and shared by every
/// context of a search space. A client chooses its map's resolution, so the cache is bounded:
///  - resolutions are keyed to the micrometre (kKeysPerMetre): nearer ones share one table, built for
///    the rounded value (a client cannot make a new one out of 0.2 + 1e-9);
///  - at most `capacity` tables are kept, the least recently used dropped first (a context that
///    plans with one keeps it alive until it moves on);
///  - a table is built outside the lock, once per key: callers asking for the one being built
///    wait for it, callers asking for any other do not.
/// A build that throws is not kept: the callers waiting for it get its exception, later ones
/// build again.
template <class T>
class PerResolution {
 public:
  static constexpr double kKeysPerMetre = 1e6;
  static constexpr std::size_t kDefaultCapacity = 4;

  explicit PerResolution(std::function<std::shared_ptr<const T>(double)> build,
                         std::size_t capacity = kDefaultCapacity)
      : build_(std::move(build)), capacity_(std::max<std::size_t>(1, capacity)) {}

  [[nodiscard]] std::shared_ptr<const T> get(double resolution) const {
    const long long key = std::llround(resolution * kKeysPerMetre);
    std::optional<std::promise<std::shared_ptr<const T>>> promise;
    std::shared_future<std::shared_ptr<const T>> table;
    std::uint64_t built_at = 0;  // identifies this call's entry
    {
      std::lock_guard lock(mutex_);
      ++clock_;
      auto it = entries_.find(key);
      if (it == entries_.end()) {
        promise.emplace();
        table = promise->get_future().share();
        built_at = clock_;
        entries_.emplace(key, Entry{table, clock_, built_at});
        evictBeyondCapacity(key);
      } else {
        it->second.used = clock_;
        table = it->second.table;
      }
    }
    if (promise) {
      try {
        // Divided, not multiplied by 1e-6: 0.2 comes back as 0.2 exactly.
        promise->set_value(build_(static_cast<double>(key) / kKeysPerMetre));
      } catch (...) {
        promise->set_exception(std::current_exception());
        std::lock_guard lock(mutex_);
        if (auto it = entries_.find(key); it != entries_.end() && it->second.created == built_at)
          entries_.erase(it);
      }
    }
    return table.get();
  }
  /// Tables kept (built or being built).
  [[nodiscard]] std::size_t size() const {
    std::lock_guard lock(mutex_);
    return entries_.size();
  }
  [[nodiscard]] std::size_t capacity() const { return capacity_; }

 private:
  struct Entry {
    std::shared_future<std::shared_ptr<const T>> table;
    std::uint64_t used;     ///< clock_ at the last get
    std::uint64_t created;  ///< clock_ when it was added
  };
  /// Drops the least recently used entries (never `keep`, the one just added) down to capacity_.
  void evictBeyondCapacity(long long keep) const {
    while (entries_.size() > capacity_) {
      auto oldest = entries_.end();
      for (auto it = entries_.begin(); it != entries_.end(); ++it) {
        if (it->first != keep && (oldest == entries_.end() || it->second.used < oldest->second.used))
          oldest = it;
      }
      if (oldest == entries_.end()) return;
      entries_.erase(oldest);
    }
  }

  std::function<std::shared_ptr<const T>(double)> build_;
  std::size_t capacity_;
  mutable std::mutex mutex_;
  mutable std::map<long long, Entry> entries_;
  mutable std::uint64_t clock_ = 0;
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

/// Times the path a search found (evaluatePath from the start speed) into the result. The pose by
/// pose check must agree with the search's swaths: a path that collides on the map it was planned
/// on is never returned, but reported as an internal error naming the first colliding pose.
Status acceptSearchPath(const Trajectory& path, double start_speed, const CollisionChecker& checker,
                        const std::string& caller, PlanResult& result);

/// The part of a lattice search space's context that does not depend on its graph: the per-map
/// data (collision checker, speed tables) and the per-resolution tables, rebuilt only when the
/// map object changes; evaluate(), repair() and reset(); and the plan pipeline every lattice
/// shares (beginPlan, resetHeuristic, searchAndAccept). A plugin's context derives from it and
/// implements plan() with its own graph between those steps.
template <class Tables>
class LatticeContextBase : public SearchContext {
 public:
  Status evaluate(const EvaluateRequest& request, PathEvaluation& result) override {
    return guard(evaluate_name_.c_str(), [&] {
      if (auto st = checkEvaluateRequest(request, "evaluate"); !st.ok()) return st;
      result = evaluatePath(request.path, request.start_speed, mapData(request.map).checker());
      return Status::success();
    });
  }
  Status repair(const RepairRequest& request, const StopCondition& stop, PlanResult& result) override {
    return guard(repair_name_.c_str(), [&] {
      if (!request.map) return invalidArgument("repair: no map");
      return repairOnLattice(request, mapData(request.map).checker(), stop, result);
    });
  }
  void reset() override {
    data_.reset();
    map_.reset();
    edge_checks_ = EdgeCheckCache{};
  }

 protected:
  /// `terrain_aware`: the checks hold the robot to its attitude limits on maps with elevation
  /// (CollisionChecker); a 2D lattice leaves it false.
  LatticeContextBase(const std::string& plugin, const RobotModel& robot, const LatticeSettings& settings,
                     const PerResolution<Tables>& tables, bool terrain_aware = false)
      : plan_name_(plugin + ".plan"),
        evaluate_name_(plugin + ".evaluate"),
        repair_name_(plugin + ".repair"),
        robot_(robot),
        settings_(settings),
        per_resolution_(tables),
        terrain_aware_(terrain_aware) {}
  /// The map a search space plans, evaluates and repairs on, made from the client's: the map
  /// itself unless a plugin derives costs of its own (a 2D lattice's slope costs). Called once per
  /// map object.
  [[nodiscard]] virtual std::shared_ptr<const CostMap> planningMap(
      const std::shared_ptr<const CostMap>& map) {
    return map;
  }
  /// The data of this map (and tables_ for its resolution), built on first use.
  const LatticeMapData& mapData(const std::shared_ptr<const CostMap>& map) {
    if (map_ != map || !data_) {
      auto tables = per_resolution_.get(map->resolution());
      auto planning = planningMap(map);
      data_ = std::make_unique<LatticeMapData>(planning, robot_, settings_.unknown, terrain_aware_);
      edge_checks_.onMap(std::move(planning), settings_.unknown);
      tables_ = std::move(tables);
      map_ = map;
    }
    return *data_;
  }

  /// The first steps of every plan: clears the result, checks the request (map, finite and on the
  /// map) and that the start's body and the goal's footprint are free; the map's data (and
  /// tables_) are ready afterwards.
  Status beginPlan(const PlanRequest& request, PlanResult& result) {
    started_ = SteadyClock::now();
    result = PlanResult{};
    if (auto st = checkPlanRequest(request, "plan"); !st.ok()) return st;
    return checkStartAndGoalFree(mapData(request.map).checker(), request, "plan");
  }
  /// The time heuristic towards the request's goal (its time in result.heuristic_ms);
  /// INVALID_ARGUMENT when the goal region has no free cell. From here on the plan's stop
  /// condition (the caller's, tightened by the settings) holds for the heuristic's searches and
  /// for the search (searchAndAccept): a heuristic that would have to search across a large map
  /// answers lower bounds once it has passed (TimeHeuristic::setStop).
  Status resetHeuristic(const PlanRequest& request, PlanResult& result, const StopCondition& caller_stop) {
    plan_stop_ = settings_.stopFor(caller_stop);
    heuristic_.setStop(&plan_stop_);
    const auto t0 = SteadyClock::now();
    heuristic_.setReuse(settings_.reuse_heuristic);
    heuristic_.setStraightLine(settings_.straight_line_heuristic);
    heuristic_.reset(*data_, request.goal.position(), settings_.goal_tolerance,
                     settings_.admissible_heuristic ? kOctileAdmissibleScale : 1.0);
    result.heuristic_ms = msSince(t0);
    switch (heuristic_.lastReset()) {
      case TimeHeuristic::LastReset::kNew: result.heuristic_search = "new"; break;
      case TimeHeuristic::LastReset::kKept: result.heuristic_search = "kept"; break;
      case TimeHeuristic::LastReset::kRepaired: result.heuristic_search = "repaired"; break;
    }
    return checkGoalRegion(heuristic_.hasSources(), request.goal, "plan");
  }
  /// ARA* over `graph` from `start` under the caller's stop condition (tightened by the
  /// settings); its outcome in `result`; the path `assemble(search path)` makes, timed and
  /// checked (acceptSearchPath); the open and closed states by `position(state)` (which returns
  /// nullopt for states that have none, such as a virtual start) when the request asks.
  template <class Graph, class Assemble, class Position>
  Status searchAndAccept(Graph& graph, std::uint32_t start, const PlanRequest& request, Assemble&& assemble,
                         Position&& position, PlanResult& result) {
    const double setup_ms = msSince(started_);
    // The heuristic stops with the search, and after it not at all.
    struct StopWith {
      TimeHeuristic& heuristic;
      ~StopWith() { heuristic.setStop(nullptr); }
    } stop_with{heuristic_};
    const SearchResult search = ara_.search(graph, start, settings_.search, plan_stop_);
    recordSearch(search, setup_ms, result);
    if (search.found) {
      const Trajectory path = assemble(search.path);
      if (auto st = acceptSearchPath(path, request.start.speed, data_->checker(), plan_name_, result);
          !st.ok())
        return st;
    }
    if (request.record_search_sets) {
      const auto collect = [&](const std::vector<std::uint32_t>& states, std::vector<Vec2>& out) {
        for (const auto s : states) {
          if (const std::optional<Vec2> p = position(s)) out.push_back(*p);
        }
      };
      collect(ara_.closedStates(), result.closed_nodes);
      collect(ara_.openStates(), result.open_nodes);
    }
    result.planning_ms = msSince(started_);
    result.context_bytes = heuristic_.scratchBytes() + ara_.scratchBytes() +
                           data_->checker().distanceField().residentBytes() + edge_checks_.residentBytes() +
                           extraContextBytes();
    return Status::success();
  }
  /// Readies edge_checks_ for a plan over `states` source states of `edges_per_state` edges whose
  /// samples and swaths reach `reach_cells` cells from their source cell, on lattice `frame`;
  /// off when the settings say so.
  void prepareEdgeChecks(std::size_t states, std::size_t edges_per_state, int reach_cells,
                         const LatticeFrame& frame) {
    const int reach = data_->blockedReach(reach_cells);
    const EdgeCheckCache::Layout layout{frame.step, frame.origin_i, frame.origin_j, frame.width,
                                        frame.height};
    edge_checks_.prepare(states, static_cast<int>(edges_per_state), reach, layout,
                         settings_.reuse_edge_checks);
  }
  /// What a plugin's own per-context data holds in memory (added to PlanResult::context_bytes).
  [[nodiscard]] virtual std::size_t extraContextBytes() const { return 0; }
  [[nodiscard]] static double msSince(SteadyClock::time_point t) {
    return std::chrono::duration<double, std::milli>(SteadyClock::now() - t).count();
  }
  [[nodiscard]] const LatticeMapData& data() const { return *data_; }
  [[nodiscard]] const std::string& planName() const { return plan_name_; }

  std::shared_ptr<const Tables> tables_;
  TimeHeuristic heuristic_;
  /// The collision results of the lattice's edges, kept across plans where the map did not change.
  EdgeCheckCache edge_checks_;

 private:
  std::string plan_name_;
  std::string evaluate_name_;
  std::string repair_name_;
  const RobotModel& robot_;
  const LatticeSettings& settings_;
  const PerResolution<Tables>& per_resolution_;
  bool terrain_aware_;
  std::shared_ptr<const CostMap> map_;
  std::unique_ptr<LatticeMapData> data_;
  AraStar ara_;
  SteadyClock::time_point started_;
  StopCondition plan_stop_;  ///< the plan's, from resetHeuristic on
};

}  // namespace tseasl::plugin
