#pragma once
// When a long computation must stop: a deadline, a cancel flag owned by the caller, and a cap on
// expansions (for reproducible experiments that must not depend on the machine's speed); and when
// an anytime search that has a solution should hand its thread over (a server whose queued work
// would otherwise miss its deadline).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <limits>

namespace tseasl {

using SteadyClock = std::chrono::steady_clock;

enum class StopReason { kNone, kDeadline, kCancelled, kExpansionLimit, kYielded };

struct StopCondition {
  SteadyClock::time_point deadline = SteadyClock::time_point::max();
  const std::atomic<bool>* cancel = nullptr;
  std::uint64_t max_expansions = std::numeric_limits<std::uint64_t>::max();
  /// Steady-clock time (nanoseconds since its epoch), set by the caller as it wants: once it has
  /// passed, an anytime search that already has a solution ends with it (kYielded) instead of
  /// improving it. Read every time the clock is.
  const std::atomic<std::int64_t>* yield_at = nullptr;

  static StopCondition after(std::chrono::nanoseconds budget) {
    StopCondition s;
    s.deadline = SteadyClock::now() + budget;
    return s;
  }
  /// The earlier deadline, the given cancel flag if this one has none, the smaller cap.
  [[nodiscard]] StopCondition tightenedBy(std::chrono::nanoseconds budget) const {
    StopCondition s = *this;
    const auto now = SteadyClock::now();
    if (budget.count() > 0 && deadline - now > budget) s.deadline = now + budget;
    return s;
  }
  /// Checks everything; the clock only when `check_clock` (callers check it every N steps).
  [[nodiscard]] StopReason check(std::uint64_t expansions, bool check_clock) const {
    if (cancel != nullptr && cancel->load(std::memory_order_relaxed)) return StopReason::kCancelled;
    if (expansions >= max_expansions) return StopReason::kExpansionLimit;
    if (check_clock && deadline != SteadyClock::time_point::max() && SteadyClock::now() >= deadline) {
      return StopReason::kDeadline;
    }
    return StopReason::kNone;
  }
  /// Whether yield_at has passed (reads the clock).
  [[nodiscard]] bool yieldDue() const {
    return yield_at != nullptr &&
           SteadyClock::now().time_since_epoch().count() >= yield_at->load(std::memory_order_relaxed);
  }
};

[[nodiscard]] inline const char* toString(StopReason r) {
  switch (r) {
    case StopReason::kNone: return "none";
    case StopReason::kDeadline: return "deadline";
    case StopReason::kCancelled: return "cancelled";
    case StopReason::kExpansionLimit: return "expansion_limit";
    case StopReason::kYielded: return "yielded";
  }
  return "?";
}

}  // namespace tseasl
