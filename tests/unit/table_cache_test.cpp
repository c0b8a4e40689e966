// The per-resolution table cache of the lattice search spaces (PerResolution): a client picks
// its map's resolution, so the cache must not grow with what clients send, and a slow build for
// one resolution must not hold up robots planning at another.
#include "tseasl/plugin/lattice_support.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <future>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace tseasl::plugin {
namespace {

using namespace std::chrono_literals;

struct Table {
  double resolution;
};

TEST(TableCache, NearbyResolutionsShareOneTableBuiltForTheRoundedValue) {
  std::atomic<int> builds{0};
  const PerResolution<Table> cache([&](double r) {
    ++builds;
    return std::make_shared<const Table>(Table{r});
  });
  const auto a = cache.get(0.2);
  const auto b = cache.get(0.2 + 1e-9);
  const auto c = cache.get(0.2 - 4e-7);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, c);
  EXPECT_EQ(builds.load(), 1);
  EXPECT_EQ(a->resolution, 0.2) << "built for the rounded value, exactly";
  EXPECT_EQ(cache.get(0.05)->resolution, 0.05);
  EXPECT_NE(cache.get(0.2 + 2e-6), a) << "a micrometre apart is another table";
}

TEST(TableCache, AResolutionChurningClientCannotGrowItBeyondItsCapacity) {
  std::atomic<int> builds{0};
  const PerResolution<Table> cache(
      [&](double r) {
        ++builds;
        return std::make_shared<const Table>(Table{r});
      },
      3);
  const auto kept = cache.get(0.2);  // a context holding its table keeps it alive
  for (int k = 1; k <= 100; ++k) {
    (void)cache.get(0.2 + k * 1e-5);
    (void)cache.get(0.2);  // the well-behaved robot's resolution stays recently used
    EXPECT_LE(cache.size(), 3U);
  }
  EXPECT_EQ(builds.load(), 101) << "0.2 was never dropped: it was always recently used";
  EXPECT_EQ(cache.get(0.2), kept);
  // Least recently used first: after three others, 0.2 is gone and is built again.
  for (int k = 1; k <= 3; ++k) (void)cache.get(0.5 + k * 1e-3);
  EXPECT_NE(cache.get(0.2), kept);
  EXPECT_EQ(kept->resolution, 0.2) << "the table a context holds outlives its eviction";
}

TEST(TableCache, ASlowBuildHoldsUpOnlyTheCallersOfItsResolutionAndRunsOnce) {
  std::mutex m;
  std::condition_variable cv;
  bool release = false;
  std::atomic<int> slow_builds{0};
  const PerResolution<Table> cache([&](double r) {
    if (r == 0.1) {
      ++slow_builds;
      std::unique_lock lock(m);
      cv.wait(lock, [&] { return release; });
    }
    return std::make_shared<const Table>(Table{r});
  });
  auto first = std::async(std::launch::async, [&] { return cache.get(0.1); });
  // Wait until the slow build has started.
  for (int k = 0; k < 500 && slow_builds.load() == 0; ++k) std::this_thread::sleep_for(2ms);
  ASSERT_EQ(slow_builds.load(), 1);
  auto second = std::async(std::launch::async, [&] { return cache.get(0.1); });
  // Another resolution is served while 0.1 is being built.
  auto other = std::async(std::launch::async, [&] { return cache.get(0.2); });
  ASSERT_EQ(other.wait_for(10s), std::future_status::ready);
  EXPECT_EQ(other.get()->resolution, 0.2);
  EXPECT_EQ(second.wait_for(50ms), std::future_status::timeout) << "it waits for the build in flight";
  {
    std::lock_guard lock(m);
    release = true;
  }
  cv.notify_all();
  const auto a = first.get();
  const auto b = second.get();
  EXPECT_EQ(a, b);
  EXPECT_EQ(slow_builds.load(), 1) << "one build for both callers";
}

TEST(TableCache, AFailedBuildIsReportedToItsCallersAndNotKept) {
  std::atomic<int> builds{0};
  const PerResolution<Table> cache([&](double r) -> std::shared_ptr<const Table> {
    if (++builds == 1)
      throw std::runtime_error("lattice_spacing is not a whole number of cells at " + std::to_string(r));
    return std::make_shared<const Table>(Table{r});
  });
  EXPECT_THROW((void)cache.get(0.3), std::runtime_error);
  EXPECT_EQ(cache.size(), 0U);
  EXPECT_EQ(cache.get(0.3)->resolution, 0.3);
  EXPECT_EQ(builds.load(), 2);
}

}  // namespace
}  // namespace tseasl::plugin
