// The 2D distance search against the Moving AI benchmark's optimal lengths.
#include "tseasl/core/movingai.hpp"
#include "test_support.hpp"
#include "tseasl/core/map_io.hpp"

#include <gtest/gtest.h>

namespace tseasl {
namespace {

struct Suite {
  const char* name;
  std::size_t queries;  ///< 0: all; otherwise that many spread evenly over every bucket
};

class MovingAiSuite : public ::testing::TestWithParam<Suite> {};

TEST_P(MovingAiSuite, EveryCheckedQueryHasTheOptimalLength) {
  const Suite s = GetParam();
  const CostMap map = loadMovingAiMap(test::sharedData(std::string("movingai/") + s.name + ".map"));
  auto all = loadMovingAiScenario(test::sharedData(std::string("movingai/") + s.name + ".map.scen"));
  std::vector<MovingAiQuery> queries;
  if (s.queries == 0 || s.queries >= all.size()) {
    queries = all;
  } else {
    const double stride = static_cast<double>(all.size()) / static_cast<double>(s.queries);
    for (std::size_t k = 0; k < s.queries; ++k) queries.push_back(all[static_cast<std::size_t>(k * stride)]);
  }
  std::size_t failed = 0;
  std::size_t unreachable = 0;
  for (const auto& o : runMovingAiScenario(map, queries)) {
    unreachable += o.query.expectsUnreachable() ? 1 : 0;
    if (!o.passed) {
      ++failed;
      ADD_FAILURE() << s.name << ": (" << o.query.start_x << "," << o.query.start_y << ") -> ("
                    << o.query.goal_x << "," << o.query.goal_y << ") expected " << o.query.optimal_length
                    << " got " << o.length;
    }
  }
  EXPECT_EQ(failed, 0U);
  EXPECT_GE(queries.size(), s.queries == 0 ? all.size() : s.queries);
  if (std::string(s.name) == "rmtst01") {
    EXPECT_EQ(unreachable, 2U);
  }
}

INSTANTIATE_TEST_SUITE_P(SharedData, MovingAiSuite,
                         ::testing::Values(Suite{"arena2", 0}, Suite{"rmtst01", 0},
                                           Suite{"AcrosstheCape", 500}, Suite{"maze512-32-9", 500}),
                         [](const auto& param_info) {
                           std::string n = param_info.param.name;
                           for (auto& c : n) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
                           return n;
                         });

}  // namespace
}  // namespace tseasl
