#pragma once
// ARA*, anytime repairing A* (Likhachev, Gordon and Thrun 2003), generic over the graph.
//
// The graph is any type with
//   std::size_t numStates() const;                        dense state ids 0 .. numStates()-1
//   double heuristic(std::uint32_t s);                    cost-to-go estimate (>= 0)
//   bool isGoal(std::uint32_t s) const;
//   template <class F> void forEachSuccessor(std::uint32_t s, F&& f);   f(successor, cost)
// and optionally
//   void onAccepted(std::uint32_t t);   called inside f when t's g improved through that edge, so
//                                       a graph can keep per-state data of the best parent (for
//                                       KEASL: the arrival speed)
//
// f = g + eps h. Each iteration improves the path until no open state has a smaller key than the
// best goal; the solution is recorded, eps is lowered by eps_step down to eps_final, INCONS is
// merged into OPEN, OPEN is re-keyed and CLOSED cleared (by an iteration stamp). In the last
// iteration (eps == 1) a closed state that improves is reopened instead of deferred, which makes
// that iteration optimal for any admissible heuristic, consistent or not. The stop condition is
// checked at every expansion (the clock every 64); when it fires the best solution so far is kept.

#include "tseasl/core/stop_condition.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

namespace tseasl {

struct SolutionStats {
  double eps = 0.0;              ///< eps of the iteration that found it (its suboptimality bound)
  double cost = 0.0;             ///< g of the goal
  std::uint64_t expansions = 0;  ///< cumulative expansions when it was found
  double time_ms = 0.0;          ///< time since the search began
};

struct SearchOptions {
  double eps_initial = 3.0;
  double eps_step = 0.5;
  double eps_final = 1.0;
  bool reopen_at_final = true;
};

struct SearchResult {
  bool found = false;
  std::vector<std::uint32_t> path;  ///< start .. goal state ids of the best solution
  double cost = std::numeric_limits<double>::infinity();
  std::vector<SolutionStats> solutions;  ///< one entry per improved solution, in order
  /// eps of the last completed iteration: the best solution is within final_eps of optimal
  /// (+inf when no iteration completed).
  double final_eps = std::numeric_limits<double>::infinity();
  StopReason stop = StopReason::kNone;  ///< kNone when the search completed at eps_final
  bool exhausted = false;               ///< OPEN emptied without reaching a goal
  std::uint64_t expansions = 0;
  double time_ms = 0.0;
};

class AraStar {
 public:
  template <class Graph>
  SearchResult search(Graph& graph, std::uint32_t start, const SearchOptions& options,
                      const StopCondition& stop);

  /// States expanded in any iteration of the last search (for drawing: closed, blue).
  [[nodiscard]] std::vector<std::uint32_t> closedStates() const;
  /// States in OPEN or INCONS when the last search ended (for drawing: open, red).
  [[nodiscard]] std::vector<std::uint32_t> openStates() const;

 private:
  struct Entry {
    double key;
    double g;
    std::uint32_t state;
    bool operator>(const Entry& o) const { return key > o.key; }
  };
  void prepare(std::size_t n);
  [[nodiscard]] bool known(std::uint32_t s) const { return seen_[s] == search_id_; }
  [[nodiscard]] bool closedNow(std::uint32_t s) const { return closed_[s] == iteration_; }
  void push(double key, double g, std::uint32_t s) {
    heap_.push_back({key, g, s});
    std::push_heap(heap_.begin(), heap_.end(), std::greater<>());
  }
  [[nodiscard]] bool stale(const Entry& e) const { return e.g != g_[e.state] || closedNow(e.state); }
  void popStale() {
    while (!heap_.empty() && stale(heap_.front())) {
      std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
      heap_.pop_back();
    }
  }

  std::vector<double> g_;
  std::vector<std::uint32_t> parent_;
  std::vector<std::uint32_t> seen_;    // == search_id_ when g_ and parent_ are valid
  std::vector<std::uint32_t> closed_;  // == iteration_ when closed in this iteration
  std::vector<std::uint32_t> incons_mark_;
  std::vector<std::uint32_t> incons_;
  std::vector<std::uint32_t> expanded_;  // every state expanded in this search (with repeats)
  std::vector<Entry> heap_;
  std::uint32_t search_id_ = 0;
  std::uint32_t iteration_ = 0;
};

template <class Graph>
SearchResult AraStar::search(Graph& graph, std::uint32_t start, const SearchOptions& options,
                             const StopCondition& stop) {
  using Clock = SteadyClock;
  const auto t0 = Clock::now();
  auto elapsedMs = [&] { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); };
  SearchResult result;
  prepare(graph.numStates());
  const std::uint32_t kNoParent = std::numeric_limits<std::uint32_t>::max();

  seen_[start] = search_id_;
  g_[start] = 0.0;
  parent_[start] = kNoParent;
  double best_goal_g = std::numeric_limits<double>::infinity();
  std::uint32_t best_goal = kNoParent;
  if (graph.isGoal(start)) {
    best_goal_g = 0.0;
    best_goal = start;
  }

  double eps = std::max(options.eps_initial, options.eps_final);
  auto key = [&](double g, std::uint32_t s) { return g + eps * graph.heuristic(s); };
  push(key(0.0, start), 0.0, start);

  auto extract = [&] {
    std::vector<std::uint32_t> path;
    for (std::uint32_t s = best_goal; s != kNoParent; s = parent_[s]) path.push_back(s);
    std::reverse(path.begin(), path.end());
    return path;
  };

  std::uint64_t expansions = 0;
  while (true) {
    const bool final_iteration = eps <= options.eps_final + 1e-12;
    const bool reopen = final_iteration && options.reopen_at_final;
    // ImprovePath.
    StopReason reason = StopReason::kNone;
    while (true) {
      popStale();
      if (heap_.empty() || !(heap_.front().key < best_goal_g)) break;
      reason = stop.check(expansions, (expansions & 63U) == 0);
      if (reason != StopReason::kNone) break;
      std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
      const Entry e = heap_.back();
      heap_.pop_back();
      const std::uint32_t s = e.state;
      closed_[s] = iteration_;
      expanded_.push_back(s);
      ++expansions;
      const double gs = g_[s];
      graph.forEachSuccessor(s, [&](std::uint32_t t, double c) {
        const double ng = gs + c;
        if (known(t) && !(ng < g_[t])) return;
        seen_[t] = search_id_;
        g_[t] = ng;
        parent_[t] = s;
        if constexpr (requires { graph.onAccepted(t); }) graph.onAccepted(t);
        if (graph.isGoal(t) && ng < best_goal_g) {
          best_goal_g = ng;
          best_goal = t;
        }
        if (closedNow(t) && !reopen) {
          if (incons_mark_[t] != search_id_) {
            incons_mark_[t] = search_id_;
            incons_.push_back(t);
          }
        } else {
          if (closedNow(t)) closed_[t] = 0;  // reopened
          push(key(ng, t), ng, t);
        }
      });
    }
    result.expansions = expansions;
    if (best_goal != kNoParent) {
      const bool improved = !result.found || best_goal_g < result.cost - 1e-12;
      if (improved) {
        // A solution found in an interrupted iteration keeps the bound last proven (its cost is
        // no higher than that solution's), or none yet.
        const double bound = reason == StopReason::kNone ? eps
                             : result.solutions.empty()  ? std::numeric_limits<double>::infinity()
                                                         : result.solutions.back().eps;
        result.found = true;
        result.cost = best_goal_g;
        result.path = extract();
        result.solutions.push_back({bound, best_goal_g, expansions, elapsedMs()});
      }
      if (reason == StopReason::kNone) result.final_eps = eps;
    }
    if (reason != StopReason::kNone) {
      result.stop = reason;
      break;
    }
    if (best_goal == kNoParent) {  // OPEN is empty: no path
      result.exhausted = true;
      break;
    }
    if (final_iteration) break;
    // Next iteration: lower eps, merge INCONS into OPEN, re-key, clear CLOSED.
    eps = std::max(options.eps_final, eps - options.eps_step);
    std::vector<Entry> old;
    old.swap(heap_);
    ++iteration_;
    for (const auto& e : old) {
      if (e.g == g_[e.state] && incons_mark_[e.state] != search_id_ + 0x80000000U) {
        incons_mark_[e.state] = search_id_ + 0x80000000U;  // dedupe marker for this rebuild
        heap_.push_back({key(e.g, e.state), e.g, e.state});
      }
    }
    for (const std::uint32_t s : incons_) {
      if (incons_mark_[s] != search_id_ + 0x80000000U) {
        incons_mark_[s] = search_id_ + 0x80000000U;
        heap_.push_back({key(g_[s], s), g_[s], s});
      }
    }
    // Reset marks so INCONS collection works again in the next iteration.
    for (const auto& e : heap_) incons_mark_[e.state] = 0;
    incons_.clear();
    std::make_heap(heap_.begin(), heap_.end(), std::greater<>());
  }
  result.time_ms = elapsedMs();
  return result;
}

}  // namespace tseasl
