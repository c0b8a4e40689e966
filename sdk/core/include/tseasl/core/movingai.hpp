#pragma once
// Checks the 2D distance search against Moving AI scenarios: 8-connected, straight step 1,
// diagonal sqrt(2), no corner cutting. Reference lengths are rounded (some files used 1.41421),
// so lengths are compared with a tolerance of max(1e-3, 1e-5 x length).

#include "tseasl/core/costmap.hpp"
#include "tseasl/core/map_io.hpp"

#include <vector>

namespace tseasl {

struct ScenarioOutcome {
  MovingAiQuery query;
  double length = 0.0;  ///< computed; +inf when unreachable
  bool passed = false;
};

/// Computes every query (the first `limit` ones when limit > 0).
[[nodiscard]] std::vector<ScenarioOutcome> runMovingAiScenario(const CostMap& map,
                                                               const std::vector<MovingAiQuery>& queries,
                                                               std::size_t limit = 0);

}  // namespace tseasl
