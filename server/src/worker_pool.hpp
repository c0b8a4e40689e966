#pragma once
// A fixed pool of threads running the server's work in two lanes:
//  - the robots' planning cycles (post): each session has at most one cycle queued or running
//    (later requests are coalesced by the session), so this lane holds at most one task per
//    session;
//  - the one-shot Plan calls (tryPostPlan): bounded, refused when full.
// A free worker takes from the lanes in turn, so a burst of Plan calls cannot starve the robots,
// nor the robots the Plan calls. A queued cycle may say by when it needs a thread (its deadline
// less what a plan needs): yieldAt() is the earliest of those, for the running cycles' anytime
// searches to end with the solution they have once it passes (StopCondition::yield_at). An exception that
// escapes a task is caught, reported and the worker goes on: no task can end the server.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace tseasl::server {

class WorkerPool {
 public:
  /// `on_failure` is told what escaped a task (from a worker thread).
  using FailureHandler = std::function<void(const std::string& what)>;
  WorkerPool(int threads, std::size_t max_queued_plans, FailureHandler on_failure = {});
  ~WorkerPool();  ///< runs what is queued, then joins
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// A planning cycle of a session; `needs_thread_by`: when it should get a thread at the latest.
  void post(std::function<void()> task, std::chrono::steady_clock::time_point needs_thread_by =
                                            std::chrono::steady_clock::time_point::max());
  /// The earliest needs_thread_by of the queued cycles (steady-clock nanoseconds; the largest
  /// value when none waits).
  [[nodiscard]] const std::atomic<std::int64_t>& yieldAt() const { return yield_at_; }
  /// A Plan call; false (and not queued) when max_queued_plans are already waiting.
  [[nodiscard]] bool tryPostPlan(std::function<void()> task);
  [[nodiscard]] std::size_t maxQueuedPlans() const { return max_queued_plans_; }

 private:
  void run();
  void runGuarded(std::function<void()>& task) noexcept;
  void updateYieldAtLocked();

  struct Cycle {
    std::function<void()> task;
    std::int64_t needs_thread_by;
  };
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Cycle> cycles_;
  std::atomic<std::int64_t> yield_at_{std::numeric_limits<std::int64_t>::max()};
  std::deque<std::function<void()>> plans_;
  std::size_t max_queued_plans_;
  bool plans_next_ = false;  ///< whose turn it is when both lanes wait
  bool stopping_ = false;
  FailureHandler on_failure_;
  std::vector<std::thread> threads_;
};

}  // namespace tseasl::server
