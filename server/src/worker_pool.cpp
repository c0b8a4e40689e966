#include "worker_pool.hpp"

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

void WorkerPool::post(std::function<void()> task) {
  {
    std::lock_guard lock(mutex_);
    cycles_.push_back(std::move(task));
  }
  wake_.notify_one();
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
      auto& lane = take_plan ? plans_ : cycles_;
      task = std::move(lane.front());
      lane.pop_front();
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
