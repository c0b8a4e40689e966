#include "worker_pool.hpp"

#include <algorithm>
#include <exception>

namespace tseasl::server {

WorkerPool::WorkerPool(int threads, std::size_t max_queued_plans, FailureHandler on_failure)
    : max_queued_plans_(max_queued_plans), on_failure_(std::move(on_failure)) {
  for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { run(); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (auto& t : threads_) t.join();
}

void WorkerPool::post(std::function<void()> task, std::chrono::steady_clock::time_point needs_thread_by) {
  {
    std::lock_guard lock(mutex_);
    const std::int64_t by = needs_thread_by == std::chrono::steady_clock::time_point::max()
                                ? std::numeric_limits<std::int64_t>::max()
                                : static_cast<std::int64_t>(needs_thread_by.time_since_epoch().count());
    cycles_.push_back({std::move(task), by});
    updateYieldAtLocked();
  }
  wake_.notify_one();
}

void WorkerPool::updateYieldAtLocked() {
  std::int64_t earliest = std::numeric_limits<std::int64_t>::max();
  for (const Cycle& c : cycles_) earliest = std::min(earliest, c.needs_thread_by);
  yield_at_.store(earliest, std::memory_order_relaxed);
}

bool WorkerPool::tryPostPlan(std::function<void()> task) {
  {
    std::lock_guard lock(mutex_);
    if (plans_.size() >= max_queued_plans_) return false;
    plans_.push_back(std::move(task));
  }
  wake_.notify_one();
  return true;
}

void WorkerPool::run() {
  for (;;) {
    std::function<void()> task;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !cycles_.empty() || !plans_.empty(); });
      if (cycles_.empty() && plans_.empty()) return;
      // In turn when both wait; otherwise whichever has work.
      const bool take_plan = !plans_.empty() && (cycles_.empty() || plans_next_);
      if (take_plan) {
        task = std::move(plans_.front());
        plans_.pop_front();
      } else {
        task = std::move(cycles_.front().task);
        cycles_.pop_front();
        updateYieldAtLocked();
      }
      plans_next_ = !take_plan;
    }
    runGuarded(task);
  }
}

void WorkerPool::runGuarded(std::function<void()>& task) noexcept {
  std::string what;
  try {
    task();
    return;
  } catch (const std::exception& e) {
    what = e.what();
  } catch (...) {
    what = "an exception of unknown type";
  }
  try {
    if (on_failure_) on_failure_(what);
  } catch (...) {  // the report itself failed (out of memory): nothing more to do
  }
}

}  // namespace tseasl::server
