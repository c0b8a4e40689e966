#include "tseasl/core/movingai.hpp"

#include "tseasl/core/grid_dijkstra.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tseasl {

namespace {
std::vector<float> unitWeights(const CostMap& map) {
  std::vector<float> w(map.cells().size());
  for (std::size_t k = 0; k < w.size(); ++k) {
    w[k] = map.cells()[k] == cost::kLethal ? GridDijkstra::kInfinity : 1.0F;
  }
  return w;
}

double distanceWith(GridDijkstra& search, const std::vector<float>& weights, const CostMap& map, int sx,
                    int sy, int gx, int gy) {
  const CellIndex s = movingAiToCell(map, sx, sy);
  const CellIndex g = movingAiToCell(map, gx, gy);
  search.reset(map.width(), map.height(), weights);
  search.addSource(g.i, g.j);
  return search.value(s.i, s.j);
}
}  // namespace

std::vector<ScenarioOutcome> runMovingAiScenario(const CostMap& map,
                                                 const std::vector<MovingAiQuery>& queries,
                                                 std::size_t limit) {
  GridDijkstra search;
  const auto weights = unitWeights(map);
  const std::size_t n = limit > 0 ? std::min(limit, queries.size()) : queries.size();
  std::vector<ScenarioOutcome> out;
  out.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto& q = queries[k];
    ScenarioOutcome o{q, distanceWith(search, weights, map, q.start_x, q.start_y, q.goal_x, q.goal_y), false};
    if (q.expectsUnreachable()) {
      o.passed = !std::isfinite(o.length);
    } else {
      o.passed = std::isfinite(o.length) &&
                 std::abs(o.length - q.optimal_length) <= std::max(1e-3, 1e-5 * q.optimal_length);
    }
    out.push_back(o);
  }
  return out;
}

}  // namespace tseasl
