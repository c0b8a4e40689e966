#pragma once
// A fixed pool of threads running the server's work in two lanes:
//  - the robots' planning cycles (post): each session has at most one cycle queued or running
//    (later requests are coalesced by the session), so this lane holds at most one task per
//    session;
//  - the one-shot Plan calls (tryPostPlan): bounded, refused when full.
// A free worker takes from the lanes in turn, so a burst of Plan calls cannot starve the robots,
// nor the robots the Plan calls. An exception that escapes a task is caught, reported and the
// worker goes on: no task can end the server.

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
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

  /// A planning cycle of a session.
  void post(std::function<void()> task);
  /// A Plan call; false (and not queued) when max_queued_plans are already waiting.
  [[nodiscard]] bool tryPostPlan(std::function<void()> task);
  [[nodiscard]] std::size_t maxQueuedPlans() const { return max_queued_plans_; }

 private:
  void run();
  void runGuarded(std::function<void()>& task) noexcept;

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> cycles_;
  std::deque<std::function<void()>> plans_;
  std::size_t max_queued_plans_;
  bool plans_next_ = false;  ///< whose turn it is when both lanes wait
  bool stopping_ = false;
  FailureHandler on_failure_;
  std::vector<std::thread> threads_;
};

}  // namespace tseasl::server
