#pragma once
// ARA*, anytime repairing A* (Likhachev, Gordon and Thrun 2003), generic over the graph.
//
// The graph is any type with
//   std::size_t numStates() const;                        dense state ids 0 .. numStates()-1
//   double heuristic(std::uint32_t s);                    cost-to-go estimate (>= 0)
//   bool isGoal(std::uint32_t s) const;
//   template <class F> void forEachSuccessor(std::uint32_t s, F&& f);   f(successor, cost)
// where f may also be asked, before an edge is costed, f.improves(successor, lower_bound): false
// when the successor already has a g no higher than g(s) + lower_bound, so an edge that costs at
// least lower_bound cannot improve it and need not be collision-checked or timed; and
// f.budget(): the best solution's cost so far minus g(s) (+inf before the first), so an edge
// whose lower bound plus the successor's heuristic is no lower than it need not be costed either
// (the successor could only ever get a key no lower than the best solution's cost, which ARA*
// never expands: the search expands the same states and finds the same solutions without it);
// f.improvesBelow(successor): the cost below which an edge improves the successor's g (+inf for a
// successor without one), so that a costing can stop as soon as its running lower bound reaches
// it; f.prefetch(successor): a hint that the successor's record is about to be read (a cache
// miss per successor is much of a search's time; the hint changes nothing else); and optionally
//   void onAccepted(std::uint32_t t);     called inside f when t's g improved through that edge, so
//                                         a graph can keep per-state data of the best parent (for
//                                         KEASL: the arrival speed)
//   void onExpand(std::uint32_t s, double g);  called before s's successors are generated
//   void beginIteration();                called when an ImprovePath iteration starts
//
// f = g + eps h. Each iteration improves the path until no open state has a smaller key than the
// best goal; the solution is recorded, eps is lowered by eps_step down to eps_final, INCONS is
// merged into OPEN, OPEN is re-keyed and CLOSED cleared (by an iteration stamp). In the last
// iteration (eps == 1) a closed state that improves is reopened instead of deferred, which makes
// that iteration optimal for any admissible heuristic, consistent or not. The stop condition is
// checked at every expansion (the clock every 64); when it fires the best solution so far is kept.
// Once the stop condition's yield_at has passed, a search that has a solution ends with it.

#include "tseasl/core/stop_condition.hpp"
#include "tseasl/core/zero_paged.hpp"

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

/// What AraStar hands to Graph::forEachSuccessor: call it with (successor, cost); ask
/// improves(successor, lower_bound) to skip costing edges that cannot lower a successor's g.
template <class Relax, class Improves, class Budget, class ImprovesBelow>
struct SuccessorSink {
  Relax& relax;
  Improves& improves_fn;
  Budget& budget_fn;
  ImprovesBelow& improves_below_fn;
  const void* records;  ///< the search's per-state records, for prefetch()
  std::size_t record_bytes;
  void operator()(std::uint32_t t, double cost) const { relax(t, cost); }
  [[nodiscard]] bool improves(std::uint32_t t, double lower_bound) const {
    return improves_fn(t, lower_bound);
  }
  [[nodiscard]] double budget() const { return budget_fn(); }
  [[nodiscard]] double improvesBelow(std::uint32_t t) const { return improves_below_fn(t); }
  void prefetch(std::uint32_t t) const {
    __builtin_prefetch(static_cast<const char*>(records) + static_cast<std::size_t>(t) * record_bytes);
  }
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
  /// Bytes of per-state records in memory (those of the states the recent searches touched).
  [[nodiscard]] std::size_t scratchBytes() const {
    return nodes_.residentBytes() + heap_.capacity() * sizeof(Entry) +
           (incons_.capacity() + expanded_.capacity()) * sizeof(std::uint32_t);
  }
  /// Above this many bytes of records, a new search starts from released pages, so that what a
  /// long-lived context keeps is bounded by one search's reach, not by the map it drove across.
  static constexpr std::size_t kKeptRecordBytes = std::size_t{32} << 20;

 private:
  struct Entry {
    double key;
    double g;
    std::uint32_t state;
    bool operator>(const Entry& o) const { return key > o.key; }
  };
  void prepare(std::size_t n);
  [[nodiscard]] bool known(std::uint32_t s) const { return nodes_[s].seen == search_id_; }
  [[nodiscard]] bool closedNow(std::uint32_t s) const { return nodes_[s].closed == iteration_; }
  void push(double key, double g, std::uint32_t s) {
    heap_.push_back({key, g, s});
    std::push_heap(heap_.begin(), heap_.end(), std::greater<>());
  }
  [[nodiscard]] bool stale(const Entry& e) const { return e.g != nodes_[e.state].g || closedNow(e.state); }
  void popStale() {
    while (!heap_.empty() && stale(heap_.front())) {
      std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
      heap_.pop_back();
    }
  }

  // One record per state, so that touching a state costs one cache line.
  struct Node {
    double g;
    std::uint32_t parent;
    std::uint32_t seen;         // == search_id_ when g and parent are valid
    std::uint32_t closed;       // == iteration_ when closed in this iteration
    std::uint32_t incons_mark;  // INCONS membership / rebuild dedupe marker
  };
  ZeroPagedArray<Node> nodes_;  // zero bytes: not seen in any search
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

  nodes_[start].seen = search_id_;
  nodes_[start].g = 0.0;
  nodes_[start].parent = kNoParent;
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
    for (std::uint32_t s = best_goal; s != kNoParent; s = nodes_[s].parent) path.push_back(s);
    std::reverse(path.begin(), path.end());
    return path;
  };

  std::uint64_t expansions = 0;
  while (true) {
    const bool final_iteration = eps <= options.eps_final + 1e-12;
    const bool reopen = final_iteration && options.reopen_at_final;
    // ImprovePath.
    if constexpr (requires { graph.beginIteration(); }) graph.beginIteration();
    StopReason reason = StopReason::kNone;
    while (true) {
      popStale();
      if (heap_.empty() || !(heap_.front().key < best_goal_g)) break;
      const bool clock = (expansions & 63U) == 0;
      reason = stop.check(expansions, clock);
      // Asked to hand the thread over: end with the solution found (never before there is one).
      if (reason == StopReason::kNone && clock && best_goal != kNoParent && stop.yieldDue())
        reason = StopReason::kYielded;
      if (reason != StopReason::kNone) break;
      std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
      const Entry e = heap_.back();
      heap_.pop_back();
      const std::uint32_t s = e.state;
      nodes_[s].closed = iteration_;
      expanded_.push_back(s);
      ++expansions;
      const double gs = nodes_[s].g;
      if constexpr (requires { graph.onExpand(s, gs); }) graph.onExpand(s, gs);
      auto relax = [&](std::uint32_t t, double c) {
        const double ng = gs + c;
        Node& nt = nodes_[t];
        if (nt.seen == search_id_ && !(ng < nt.g)) return;
        nt.seen = search_id_;
        nt.g = ng;
        nt.parent = s;
        if constexpr (requires { graph.onAccepted(t); }) graph.onAccepted(t);
        if (graph.isGoal(t) && ng < best_goal_g) {
          best_goal_g = ng;
          best_goal = t;
        }
        if (closedNow(t) && !reopen) {
          if (nodes_[t].incons_mark != search_id_) {
            nodes_[t].incons_mark = search_id_;
            incons_.push_back(t);
          }
        } else {
          if (closedNow(t)) nodes_[t].closed = 0;  // reopened
          push(key(ng, t), ng, t);
        }
      };
      auto improves = [&](std::uint32_t t, double lower_bound) {
        return nodes_[t].seen != search_id_ || gs + lower_bound < nodes_[t].g;
      };
      auto budget = [&] { return best_goal_g - gs; };
      auto improves_below = [&](std::uint32_t t) {
        return nodes_[t].seen != search_id_ ? std::numeric_limits<double>::infinity() : nodes_[t].g - gs;
      };
      graph.forEachSuccessor(
          s, SuccessorSink<decltype(relax), decltype(improves), decltype(budget), decltype(improves_below)>{
                 relax, improves, budget, improves_below, nodes_.data(), sizeof(Node)});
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
      if (e.g == nodes_[e.state].g && nodes_[e.state].incons_mark != search_id_ + 0x80000000U) {
        nodes_[e.state].incons_mark = search_id_ + 0x80000000U;  // dedupe marker for this rebuild
        heap_.push_back({key(e.g, e.state), e.g, e.state});
      }
    }
    for (const std::uint32_t s : incons_) {
      if (nodes_[s].incons_mark != search_id_ + 0x80000000U) {
        nodes_[s].incons_mark = search_id_ + 0x80000000U;
        heap_.push_back({key(nodes_[s].g, s), nodes_[s].g, s});
      }
    }
    // Reset marks so INCONS collection works again in the next iteration.
    for (const auto& e : heap_) nodes_[e.state].incons_mark = 0;
    incons_.clear();
    std::make_heap(heap_.begin(), heap_.end(), std::greater<>());
  }
  result.time_ms = elapsedMs();
  return result;
}

}  // namespace tseasl
