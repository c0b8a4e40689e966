// The server's worker pool: the Plan lane is bounded, the lanes take turns, and an exception
// that escapes a task is caught and reported without ending the worker.
#include "worker_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace tseasl::server {
namespace {

using namespace std::chrono_literals;

/// Holds the pool's only worker until released.
struct Gate {
  std::mutex m;
  std::condition_variable cv;
  bool open = false;
  std::atomic<bool> entered{false};
  void wait() {
    entered = true;
    std::unique_lock lock(m);
    cv.wait(lock, [&] { return open; });
  }
  void release() {
    {
      std::lock_guard lock(m);
      open = true;
    }
    cv.notify_all();
  }
  void waitEntered() const {
    for (int k = 0; k < 1000 && !entered; ++k) std::this_thread::sleep_for(1ms);
  }
};

TEST(WorkerPool, ThePlanLaneIsBoundedAndTheLanesTakeTurns) {
  std::mutex m;
  std::vector<std::string> order;
  const auto record = [&](const std::string& what) {
    return [&, what] {
      std::lock_guard lock(m);
      order.push_back(what);
    };
  };
  Gate gate;
  {
    WorkerPool pool(1, 2);
    pool.post([&] { gate.wait(); });
    gate.waitEntered();
    EXPECT_TRUE(pool.tryPostPlan(record("plan1")));
    EXPECT_TRUE(pool.tryPostPlan(record("plan2")));
    EXPECT_FALSE(pool.tryPostPlan(record("plan3"))) << "two Plan calls wait already";
    for (int k = 1; k <= 3; ++k) pool.post(record("cycle" + std::to_string(k)));
    gate.release();
  }  // the destructor runs what is queued
  EXPECT_EQ(order, (std::vector<std::string>{"plan1", "cycle1", "plan2", "cycle2", "cycle3"}));
}

TEST(WorkerPool, YieldAtIsTheEarliestQueuedCyclesNeedForAThread) {
  constexpr auto kNone = std::numeric_limits<std::int64_t>::max();
  const auto ns = [](std::chrono::steady_clock::time_point t) {
    return static_cast<std::int64_t>(t.time_since_epoch().count());
  };
  Gate gate;
  WorkerPool pool(1, 2);
  EXPECT_EQ(pool.yieldAt().load(), kNone);
  pool.post([&] { gate.wait(); }, std::chrono::steady_clock::now());
  gate.waitEntered();
  // The running cycle no longer counts; the queued ones do, the earliest of them.
  EXPECT_EQ(pool.yieldAt().load(), kNone);
  const auto t0 = std::chrono::steady_clock::now();
  std::atomic<int> ran{0};
  pool.post([&] { ++ran; }, t0 + 300ms);
  EXPECT_EQ(pool.yieldAt().load(), ns(t0 + 300ms));
  pool.post([&] { ++ran; }, t0 + 100ms);
  pool.post([&] { ++ran; });  // no deadline: never asks
  EXPECT_EQ(pool.yieldAt().load(), ns(t0 + 100ms));
  // Plan calls do not ask.
  EXPECT_TRUE(pool.tryPostPlan([&] { ++ran; }));
  EXPECT_EQ(pool.yieldAt().load(), ns(t0 + 100ms));
  gate.release();
  for (int k = 0; k < 2000 && ran < 4; ++k) std::this_thread::sleep_for(1ms);
  EXPECT_EQ(ran.load(), 4);
  EXPECT_EQ(pool.yieldAt().load(), kNone) << "nothing waits any more";
}

TEST(WorkerPool, AnExceptionThatEscapesATaskIsReportedAndTheWorkerGoesOn) {
  std::vector<std::string> failures;
  std::mutex m;
  std::atomic<int> ran{0};
  {
    WorkerPool pool(1, 4, [&](const std::string& what) {
      std::lock_guard lock(m);
      failures.push_back(what);
    });
    pool.post([] { throw std::runtime_error("a bug in a cycle"); });
    EXPECT_TRUE(pool.tryPostPlan([] { throw 42; }));
    pool.post([&] { ++ran; });
    EXPECT_TRUE(pool.tryPostPlan([&] { ++ran; }));
  }
  EXPECT_EQ(ran.load(), 2);
  ASSERT_EQ(failures.size(), 2U);
  EXPECT_EQ(failures[0], "a bug in a cycle");
  EXPECT_EQ(failures[1], "an exception of unknown type");
}

}  // namespace
}  // namespace tseasl::server
