// Grid Dijkstra, ARA*, and ARA* on the lattice against an exhaustive Dijkstra of the same graph.
#include "test_support.hpp"
#include "tseasl/core/ara_star.hpp"
#include "tseasl/core/edge_check_cache.hpp"
#include "tseasl/core/grid_dijkstra.hpp"
#include "tseasl/core/lattice_search.hpp"
#include "tseasl/core/zero_paged.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>

namespace tseasl {
namespace {

TEST(GridDijkstra, OctileDistancesWithoutCornerCutting) {
  const int w = 10;
  const int h = 10;
  std::vector<float> weights(static_cast<std::size_t>(w * h), 1.0F);
  GridDijkstra d;
  d.reset(w, h, weights);
  d.addSource(0, 0);
  EXPECT_DOUBLE_EQ(d.value(3, 0), 3.0);
  EXPECT_NEAR(d.value(4, 2), 2.0 + 2.0 * std::numbers::sqrt2, 1e-5);
  // Block (1, 0) and (0, 1): without corner cutting (1, 1) is unreachable from (0, 0).
  weights[1] = GridDijkstra::kInfinity;
  weights[static_cast<std::size_t>(w)] = GridDijkstra::kInfinity;
  d.reset(w, h, weights);
  d.addSource(0, 0);
  EXPECT_TRUE(std::isinf(d.value(1, 1)));
  d.reset(w, h, weights, true);
  d.addSource(0, 0);
  EXPECT_NEAR(d.value(1, 1), std::numbers::sqrt2, 1e-6);
}

/// Random weights on a w x h grid: blocked with probability 1 / block_one_in, else 0.5 to 2.5;
/// cell 0 open.
std::vector<float> randomWeights(std::mt19937& rng, int w, int h, unsigned block_one_in) {
  std::vector<float> weights(static_cast<std::size_t>(w * h));
  for (auto& x : weights)
    x = rng() % block_one_in == 0 ? GridDijkstra::kInfinity : 0.5F + static_cast<float>(rng() % 100) / 50.0F;
  weights[0] = 1.0F;
  return weights;
}

/// A search from cell 0 settled everywhere.
void expandFromCorner(GridDijkstra& full, int w, int h, const std::vector<float>& weights, bool corners) {
  full.reset(w, h, weights, corners);
  full.addSource(0, 0);
  full.expandAll();
}

/// `samples` random cells have the same value in both searches.
void expectSameValues(GridDijkstra& got, GridDijkstra& want, std::mt19937& rng, int samples) {
  for (int k = 0; k < samples; ++k) {
    const int i = static_cast<int>(rng() % static_cast<unsigned>(want.width()));
    const int j = static_cast<int>(rng() % static_cast<unsigned>(want.height()));
    const double a = got.value(i, j);
    const double b = want.value(i, j);
    if (std::isinf(b)) {
      EXPECT_TRUE(std::isinf(a)) << i << "," << j;
    } else {
      EXPECT_DOUBLE_EQ(a, b) << i << "," << j;
    }
  }
}

TEST(GridDijkstra, LazyValuesEqualTheFullExpansion) {
  std::mt19937 rng(5);
  const int w = 60;
  const int h = 40;
  const std::vector<float> weights = randomWeights(rng, w, h, 7);
  GridDijkstra full;
  expandFromCorner(full, w, h, weights, false);
  GridDijkstra lazy;
  lazy.reset(w, h, weights);
  lazy.addSource(0, 0);
  expectSameValues(lazy, full, rng, 300);
}

TEST(GridDijkstra, ABlockedCellIsAnsweredWithoutExpandingTheGrid) {
  std::vector<float> weights(100 * 100, 1.0F);
  weights[50 * 100 + 50] = GridDijkstra::kInfinity;
  GridDijkstra d;
  d.reset(100, 100, weights);
  d.addSource(0, 0);
  EXPECT_TRUE(std::isinf(d.value(50, 50)));
  EXPECT_EQ(d.expansions(), 0U);  // it can never be settled, so nothing was searched for it
  EXPECT_DOUBLE_EQ(d.value(2, 0), 2.0);
}

TEST(GridDijkstra, WeightsAskedForLazilyGiveTheSameValuesAndOnlyWhereTheSearchWent) {
  std::mt19937 rng(9);
  const int w = 400;
  const int h = 300;
  const std::vector<float> weights = randomWeights(rng, w, h, 9);
  GridDijkstra full;
  expandFromCorner(full, w, h, weights, true);
  std::size_t asked = 0;
  const auto weight = [&](int i, int j) {
    ++asked;
    return weights[static_cast<std::size_t>(j * w + i)];
  };
  GridDijkstra lazy;
  lazy.reset(w, h, weight, true, false);
  lazy.addSource(0, 0);
  // A query near the source asks for the weights of that corner only.
  (void)lazy.value(5, 5);
  EXPECT_LT(asked, 2000U);
  expectSameValues(lazy, full, rng, 300);
  // A new search with the same weights asks for none of those again and gives the same values.
  const std::size_t before = asked;
  lazy.reset(w, h, weight, true, true);
  lazy.addSource(0, 0);
  EXPECT_DOUBLE_EQ(lazy.value(5, 5), full.value(5, 5));
  EXPECT_EQ(asked, before);
  // A new search with other weights (not the same) does not reuse them.
  std::vector<float> other = weights;
  for (auto& x : other) x = std::isfinite(x) ? 2.0F * x : x;
  lazy.reset(
      w, h, [&](int i, int j) { return other[static_cast<std::size_t>(j * w + i)]; }, true, false);
  lazy.addSource(0, 0);
  EXPECT_DOUBLE_EQ(lazy.value(5, 5), 2.0 * full.value(5, 5));
}

TEST(GridDijkstra, UpdatedWeightsGiveANewSearchsValuesWithAndWithoutCornerCutting) {
  std::mt19937 rng(17);
  const int w = 90;
  const int h = 70;
  for (const bool corners : {false, true}) {
    std::vector<float> weights(static_cast<std::size_t>(w * h));
    for (auto& x : weights)
      x = rng() % 8 == 0 ? GridDijkstra::kInfinity : 0.5F + static_cast<float>(rng() % 100) / 50.0F;
    weights[static_cast<std::size_t>(10 * w + 10)] = 1.0F;
    weights[static_cast<std::size_t>(60 * w + 80)] = 1.0F;
    GridDijkstra updated;
    const auto from = [&](const std::vector<float>& v) {
      return [&v](int i, int j) { return v[static_cast<std::size_t>(j * w + i)]; };
    };
    std::vector<float> current = weights;
    updated.reset(w, h, from(current), corners, false);
    updated.addSource(10, 10);
    updated.addSource(80, 60);  // two sources
    std::size_t touched = 0;
    for (int step = 0; step < 60; ++step) {
      // Blocks of cells raised, lowered, blocked or opened, sometimes over a source.
      std::vector<float> next = current;
      std::vector<std::uint32_t> changed;
      const int size = 1 + static_cast<int>(rng() % 8);
      // Some blocks at the grid's edges.
      const int i0 = step % 10 == 7   ? 8
                     : step % 10 == 3 ? 0
                     : step % 10 == 5 ? w - size
                                      : static_cast<int>(rng() % static_cast<unsigned>(w - size));
      const int j0 = step % 10 == 7   ? 8
                     : step % 10 == 3 ? h - size
                     : step % 10 == 5 ? 0
                                      : static_cast<int>(rng() % static_cast<unsigned>(h - size));
      const unsigned kind = rng() % 4;
      for (int j = j0; j < j0 + size; ++j) {
        for (int i = i0; i < i0 + size; ++i) {
          float& x = next[static_cast<std::size_t>(j * w + i)];
          if ((i == 10 && j == 10) || (i == 80 && j == 60)) continue;  // the sources stay open
          x = kind == 0   ? GridDijkstra::kInfinity
              : kind == 1 ? 0.3F + static_cast<float>(rng() % 10) / 20.0F
              : kind == 2 ? 2.0F + static_cast<float>(rng() % 10)
                          : (std::isfinite(x) ? x * 0.5F : 1.0F);
          changed.push_back(updated.cellId(i, j));
        }
      }
      // More is allowed than changed: some lists also name the unchanged ring around the block
      // (the grid's border too where the block touches it), repeat cells and come out of order.
      if (step % 3 == 1) {
        for (int j = j0 - 1; j <= j0 + size; ++j)
          for (int i = i0 - 1; i <= i0 + size; ++i)
            if (i < i0 || j < j0 || i >= i0 + size || j >= j0 + size) changed.push_back(updated.cellId(i, j));
      }
      if (step % 3 == 2) {
        const std::vector<std::uint32_t> once = changed;
        changed.insert(changed.end(), once.begin(), once.end());
        std::shuffle(changed.begin(), changed.end(), rng);
      }
      current = next;
      touched += updated.updateWeights(from(current), changed);
      GridDijkstra fresh;
      fresh.reset(w, h, current, corners);
      fresh.addSource(10, 10);
      fresh.addSource(80, 60);
      const auto same = [&](int i, int j) {
        const double a = updated.value(i, j);
        const double b = fresh.value(i, j);
        if (std::isinf(b)) {
          ASSERT_TRUE(std::isinf(a)) << "step " << step << " cell " << i << "," << j;
        } else {
          ASSERT_EQ(a, b) << "step " << step << " cell " << i << "," << j << " corners " << corners;
        }
      };
      if (step % 4 == 0) {
        for (int j = 0; j < h; ++j)
          for (int i = 0; i < w; ++i) same(i, j);
      } else {
        for (int k = 0; k < (step % 4 == 1 ? 3 : 200); ++k)
          same(static_cast<int>(rng() % static_cast<unsigned>(w)),
               static_cast<int>(rng() % static_cast<unsigned>(h)));
      }
    }
    EXPECT_GT(touched, 100U);  // the repairs had work to do
  }
}

TEST(GridDijkstra, ASearchNearItsSourceOnAHugeGridKeepsLittleMemory) {
  // 4000 x 4000 cells: the records would take 256 MB written out; a query 20 cells away touches
  // a few pages of them.
  GridDijkstra d;
  d.reset(
      4000, 4000, [](int, int) { return 1.0F; }, true, false);
  d.addSource(2000, 2000);
  EXPECT_DOUBLE_EQ(d.value(2020, 2000), 20.0);
  EXPECT_LT(d.scratchBytes(), std::size_t{4} << 20);
}

TEST(ZeroPagedArray, IsZeroUntilWrittenAndAgainAfterClear) {
  ZeroPagedArray<double> a(1 << 22);  // 32 MB of address space
  EXPECT_EQ(a.size(), std::size_t{1} << 22);
  EXPECT_LT(a.residentBytes(), std::size_t{1} << 16);
  for (std::size_t i = 0; i < a.size(); i += 4096) EXPECT_EQ(a[i], 0.0);
  for (std::size_t i = 0; i < 10000; ++i) a[i] = 1.5;
  EXPECT_GE(a.residentBytes(), 10000 * sizeof(double));
  EXPECT_EQ(a[9999], 1.5);
  a.clear();
  EXPECT_EQ(a[9999], 0.0);
  ZeroPagedArray<double> b = std::move(a);
  EXPECT_EQ(b.size(), std::size_t{1} << 22);
  EXPECT_TRUE(a.empty());  // NOLINT(bugprone-use-after-move): moved-from is empty by contract
}

/// A 4-connected grid with unit costs and a Manhattan heuristic, for the generic ARA* tests.
struct GridGraph {
  int w, h;
  std::vector<bool> blocked;
  int goal;
  [[nodiscard]] std::size_t numStates() const { return static_cast<std::size_t>(w * h); }
  double heuristic(std::uint32_t s) const {
    const int x = static_cast<int>(s) % w;
    const int y = static_cast<int>(s) / w;
    return std::abs(x - goal % w) + std::abs(y - goal / w);
  }
  [[nodiscard]] bool isGoal(std::uint32_t s) const { return static_cast<int>(s) == goal; }
  template <class F>
  void forEachSuccessor(std::uint32_t s, F&& f) const {
    const int x = static_cast<int>(s) % w;
    const int y = static_cast<int>(s) / w;
    const int dx[4] = {1, -1, 0, 0};
    const int dy[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int nx = x + dx[k];
      const int ny = y + dy[k];
      if (nx < 0 || ny < 0 || nx >= w || ny >= h || blocked[static_cast<std::size_t>(ny * w + nx)]) continue;
      f(static_cast<std::uint32_t>(ny * w + nx), 1.0 + 0.01 * ((nx * 7 + ny * 3) % 5));
    }
  }
};

/// The grid graph counting the edges it "costs"; with ask_first, it asks ARA* before each whether
/// the edge, at its lower bound (1: every cost here is at least 1), could still lower the
/// successor's g, and skips it if not.
struct CountingGridGraph {
  GridGraph& g;
  bool ask_first = false;
  std::size_t costed = 0;
  [[nodiscard]] std::size_t numStates() const { return g.numStates(); }
  double heuristic(std::uint32_t s) const { return g.heuristic(s); }
  [[nodiscard]] bool isGoal(std::uint32_t s) const { return g.isGoal(s); }
  template <class F>
  void forEachSuccessor(std::uint32_t s, F&& f) {
    g.forEachSuccessor(s, [&](std::uint32_t t, double c) {
      if (ask_first && !f.improves(t, 1.0)) return;
      ++costed;
      f(t, c);
    });
  }
};

GridGraph randomGrid(unsigned seed) {
  std::mt19937 rng(seed);
  GridGraph g{50, 50, std::vector<bool>(2500, false), 49 * 50 + 49};
  for (int k = 0; k < 700; ++k) g.blocked[rng() % 2500] = true;
  g.blocked[0] = false;
  g.blocked[static_cast<std::size_t>(g.goal)] = false;
  return g;
}

TEST(AraStar, AnytimeSolutionsImproveWithinTheirBounds) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    GridGraph g = randomGrid(seed);
    AraStar ara;
    const SearchResult optimal = ara.search(g, 0, {1.0, 0.5, 1.0, true}, {});
    const SearchResult anytime = ara.search(g, 0, {4.0, 0.5, 1.0, true}, {});
    ASSERT_EQ(optimal.found, anytime.found);
    if (!optimal.found) {
      EXPECT_TRUE(optimal.exhausted);
      continue;
    }
    EXPECT_NEAR(anytime.cost, optimal.cost, 1e-9);
    double last = std::numeric_limits<double>::infinity();
    for (const auto& s : anytime.solutions) {
      EXPECT_LT(s.cost, last);
      EXPECT_LE(s.cost, s.eps * optimal.cost + 1e-9);
      last = s.cost;
    }
    EXPECT_EQ(anytime.final_eps, 1.0);
    EXPECT_EQ(anytime.stop, StopReason::kNone);
    // The path is connected and starts and ends where it should.
    EXPECT_EQ(anytime.path.front(), 0U);
    EXPECT_EQ(anytime.path.back(), static_cast<std::uint32_t>(g.goal));
  }
}

TEST(AraStar, SkippingEdgesThatCannotImproveChangesNothingButTheWork) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    GridGraph g = randomGrid(seed);
    CountingGridGraph eager{g, false};
    CountingGridGraph lazy{g, true};
    AraStar a;
    AraStar b;
    const SearchResult full = a.search(eager, 0, {3.0, 0.5, 1.0, true}, {});
    const SearchResult skipped = b.search(lazy, 0, {3.0, 0.5, 1.0, true}, {});
    ASSERT_EQ(full.found, skipped.found) << "seed " << seed;
    EXPECT_EQ(full.path, skipped.path) << "seed " << seed;
    EXPECT_EQ(full.cost, skipped.cost) << "seed " << seed;
    EXPECT_EQ(full.expansions, skipped.expansions) << "seed " << seed;
    ASSERT_EQ(full.solutions.size(), skipped.solutions.size());
    if (full.found) {
      EXPECT_LT(lazy.costed, eager.costed) << "seed " << seed;
    }
  }
}

TEST(AraStar, StopsOnCancelDeadlineAndExpansionCapKeepingTheBestSoFar) {
  GridGraph g = randomGrid(3);
  AraStar ara;
  std::atomic<bool> cancel{true};
  StopCondition cancelled;
  cancelled.cancel = &cancel;
  const SearchResult c = ara.search(g, 0, {3.0, 0.5, 1.0, true}, cancelled);
  EXPECT_EQ(c.stop, StopReason::kCancelled);
  EXPECT_FALSE(c.found);
  EXPECT_EQ(c.expansions, 0U);
  const SearchResult past =
      ara.search(g, 0, {3.0, 0.5, 1.0, true}, StopCondition::after(std::chrono::nanoseconds(0)));
  EXPECT_EQ(past.stop, StopReason::kDeadline);
  // A cap between the first solution and the optimum keeps the first solution.
  const SearchResult full = ara.search(g, 0, {3.0, 0.5, 1.0, true}, {});
  ASSERT_TRUE(full.found);
  ASSERT_GE(full.solutions.size(), 1U);
  StopCondition cap;
  cap.max_expansions = full.solutions.front().expansions + 1;
  const SearchResult capped = ara.search(g, 0, {3.0, 0.5, 1.0, true}, cap);
  EXPECT_TRUE(capped.found);
  EXPECT_EQ(capped.stop, StopReason::kExpansionLimit);
  EXPECT_GE(capped.cost, full.cost - 1e-12);
}

TEST(AraStar, YieldsWithItsFirstSolutionOnceAskedAndNeverBeforeHavingOne) {
  GridGraph g = randomGrid(3);
  AraStar ara;
  const SearchResult full = ara.search(g, 0, {3.0, 0.5, 1.0, true}, {});
  ASSERT_TRUE(full.found);
  ASSERT_GT(full.solutions.size(), 1U) << "the grid's search should improve its first solution";
  // Asked to yield from the start: it searches on to its first solution, then ends with it.
  std::atomic<std::int64_t> yield_at{0};
  StopCondition asked;
  asked.yield_at = &yield_at;
  const SearchResult yielded = ara.search(g, 0, {3.0, 0.5, 1.0, true}, asked);
  ASSERT_TRUE(yielded.found);
  EXPECT_EQ(yielded.stop, StopReason::kYielded);
  EXPECT_EQ(yielded.solutions.size(), 1U);
  EXPECT_EQ(yielded.cost, full.solutions.front().cost);
  EXPECT_LT(yielded.expansions, full.expansions);
  // Not yet due (a time far ahead): the same search as without it.
  yield_at = std::numeric_limits<std::int64_t>::max();
  const SearchResult not_due = ara.search(g, 0, {3.0, 0.5, 1.0, true}, asked);
  EXPECT_EQ(not_due.stop, StopReason::kNone);
  EXPECT_EQ(not_due.expansions, full.expansions);
  EXPECT_EQ(not_due.path, full.path);
  EXPECT_STREQ(toString(StopReason::kYielded), "yielded");
}

/// The lattice graph with h = 0: ARA* at eps = 1 is then plain Dijkstra.
struct ZeroHeuristic {
  PlainLatticeGraph& g;
  [[nodiscard]] std::size_t numStates() const { return g.numStates(); }
  double heuristic(std::uint32_t) const { return 0.0; }
  [[nodiscard]] bool isGoal(std::uint32_t s) const { return g.isGoal(s); }
  template <class F>
  void forEachSuccessor(std::uint32_t s, F&& f) {
    g.forEachSuccessor(s, std::forward<F>(f));
  }
};

TEST(LatticeFrame, WorldAnchoredPointsStayPutWhenTheMapShiftsByWholeCells) {
  // Two maps of one world, the second's origin 3 cells west and 2 cells north of the first's.
  const CostMap a = test::emptyMap(100, 80, 0.2, 0.0, 0.0);
  const CostMap b = test::emptyMap(100, 80, 0.2, -0.6, 0.4);
  const LatticeFrame fa = LatticeFrame::worldAnchored(a, 5);
  const LatticeFrame fb = LatticeFrame::worldAnchored(b, 5);
  auto wrapped = [](double v) { return std::fmod(std::fmod(v, 1.0) + 1.0, 1.0); };
  const Vec2 pa = a.cellCenter(fa.origin_i, fa.origin_j);
  const Vec2 pb = b.cellCenter(fb.origin_i, fb.origin_j);
  EXPECT_NEAR(wrapped(pa.x()), wrapped(pb.x()), 1e-9);
  EXPECT_NEAR(wrapped(pa.y()), wrapped(pb.y()), 1e-9);
  // The nearest point of a cell, clamped to the frame.
  const auto [li, lj] = fa.nearestPoint({fa.origin_i + 7, fa.origin_j + 2});
  EXPECT_EQ(li, 1);
  EXPECT_EQ(lj, 0);
  const auto [ci, cj] = fa.nearestPoint({-50, 1000});
  EXPECT_EQ(ci, 0);
  EXPECT_EQ(cj, fa.height - 1);
}

/// A patch of a random kind at a random place (or over the goal): freed, blocked, brush, unknown.
void randomPatch(CostMap& map, std::mt19937& rng, bool at_goal, const CellIndex& goal) {
  const int size = 4 + static_cast<int>(rng() % 26);
  const int i0 = at_goal ? goal.i - size / 2 : static_cast<int>(rng() % static_cast<unsigned>(map.width()));
  const int j0 = at_goal ? goal.j - size / 2 : static_cast<int>(rng() % static_cast<unsigned>(map.height()));
  const unsigned kind = rng() % 4;
  for (int j = j0; j < j0 + size; ++j) {
    for (int i = i0; i < i0 + size; ++i) {
      if (!map.inBounds(i, j)) continue;
      const std::uint8_t v = kind == 0   ? cost::kFree
                             : kind == 1 ? (rng() % 3 == 0 ? cost::kLethal : map.at(i, j))
                             : kind == 2 ? static_cast<std::uint8_t>(rng() % 200)
                                         : cost::kUnknown;
      map.set(i, j, v);
    }
  }
}

TEST(TimeHeuristic, ARepairedSearchHasANewSearchsValuesCellByCell) {
  const RobotModel robot = RobotModel::warthog();
  std::mt19937 rng(21);
  for (const auto policy : {UnknownCellPolicy{}, UnknownCellPolicy{UnknownCellPolicy::Kind::kLethal, 0}}) {
    CostMap map = test::emptyMap(140, 100, 0.2);
    for (int k = 0; k < 40; ++k) randomPatch(map, rng, false, {});
    const Vec2 goal{22.0, 10.0};
    const CellIndex goal_cell = map.worldToCell(goal.x(), goal.y());
    for (int j = goal_cell.j - 8; j <= goal_cell.j + 8; ++j)
      for (int i = goal_cell.i - 8; i <= goal_cell.i + 8; ++i) map.set(i, j, cost::kFree);
    TimeHeuristic reused;
    std::map<TimeHeuristic::LastReset, int> kinds;
    std::size_t compared = 0;
    for (int step = 0; step < 40; ++step) {
      // Most steps patch somewhere (freeing, blocking, brush, unknown), some at the goal, some
      // not at all.
      if (step % 9 == 4) {
        randomPatch(map, rng, true, goal_cell);
      } else if (step % 7 != 3) {
        for (int k = 0; k < 1 + static_cast<int>(rng() % 3); ++k) randomPatch(map, rng, false, {});
      }
      const auto shared = std::make_shared<const CostMap>(map);
      const LatticeMapData data(shared, robot, policy);
      reused.reset(data, goal, 1.0, 1.0);
      if (step > 0) ++kinds[reused.lastReset()];
      TimeHeuristic fresh;
      fresh.setReuse(false);
      fresh.reset(data, goal, 1.0, 1.0);
      ASSERT_EQ(reused.hasSources(), fresh.hasSources());
      if (!fresh.hasSources()) continue;
      const auto same = [&](int i, int j) {
        const double a = reused.at(i, j);
        const double b = fresh.at(i, j);
        if (std::isinf(b)) {
          ASSERT_TRUE(std::isinf(a)) << "step " << step << " cell " << i << "," << j;
        } else {
          ASSERT_EQ(a, b) << "step " << step << " cell " << i << "," << j;  // bit for bit
        }
        ++compared;
      };
      if (step % 3 == 0) {
        // Every cell (the reused search is then settled everywhere).
        for (int j = 0; j < map.height(); ++j)
          for (int i = 0; i < map.width(); ++i) same(i, j);
      } else {
        // A few cells, so the next step repairs a search that stopped part way.
        const int n = step % 3 == 1 ? 5 : 300;
        for (int k = 0; k < n; ++k) same(static_cast<int>(rng() % 140U), static_cast<int>(rng() % 100U));
      }
    }
    // Every path was taken: repaired, kept (no change), new (a change at the goal).
    EXPECT_GT(kinds[TimeHeuristic::LastReset::kRepaired], 10) << kinds[TimeHeuristic::LastReset::kNew];
    EXPECT_GT(kinds[TimeHeuristic::LastReset::kKept], 0);
    EXPECT_GT(kinds[TimeHeuristic::LastReset::kNew], 0);
    EXPECT_GT(compared, 100000U);
  }
}

/// The farthest a motion's samples and swath reach from its source cell, over a table.
int motionReach(const MotionTable& table) {
  int reach = 0;
  for (int k = 0; k < kNumHeadings; ++k)
    for (const Motion& m : table.forHeading(k)) reach = std::max(reach, m.reachCells());
  return reach;
}

TEST(EdgeCheckCache, KeptResultsAreANewChecksOnRandomPatchSequences) {
  const RobotModel robot = RobotModel::warthog();
  const MotionTable table(ControlSet::generate({}), robot, 0.2);
  int slots = 0;
  for (int k = 0; k < kNumHeadings; ++k)
    slots = std::max(slots, static_cast<int>(table.forHeading(k).size()));
  const int reach = motionReach(table);
  std::mt19937 rng(5);
  for (const auto policy : {UnknownCellPolicy{}, UnknownCellPolicy{UnknownCellPolicy::Kind::kLethal, 0}}) {
    CostMap map = test::emptyMap(150, 110, 0.2);
    for (int k = 0; k < 30; ++k) randomPatch(map, rng, false, {});
    EdgeCheckCache cache;
    std::size_t kept = 0, kept_blocked = 0, checked = 0;
    std::uint32_t highest_epoch = 0;
    for (int step = 0; step < 40; ++step) {
      // Patches that free, block, brush or hide cells, several or none a step.
      if (step % 6 != 5) {
        for (int k = 0; k < 1 + static_cast<int>(rng() % 3); ++k) randomPatch(map, rng, false, {});
      }
      const auto shared = std::make_shared<const CostMap>(map);
      const LatticeMapData data(shared, robot, policy);
      const LatticeFrame frame = LatticeFrame::worldAnchored(map, table.cellsPerLatticeStep());
      cache.onMap(shared, policy);
      cache.prepare(frame.numStates(), slots, data.blockedReach(reach),
                    {frame.step, frame.origin_i, frame.origin_j, frame.width, frame.height});
      highest_epoch = std::max(highest_epoch, cache.epoch());
      // Every state in some steps, a random third in the others (so results of states left out
      // for a few steps are kept across several changes).
      for (std::uint32_t s = 0; s < frame.numStates(); ++s) {
        if (step % 4 != 0 && rng() % 3 != 0) continue;
        const CellIndex c = frame.cell(s);
        const auto& motions = table.forHeading(frame.heading(s));
        for (std::size_t slot = 0; slot < motions.size(); ++slot) {
          const bool fresh = data.motionBlocked(motions[slot], c.i, c.j);
          const int known = cache.lookup(s, static_cast<int>(slot), c);
          if (known < 0) {
            cache.store(s, static_cast<int>(slot), c, fresh);
          } else {
            ASSERT_EQ(known == 1, fresh) << "step " << step << " state " << s << " motion " << slot;
            ++kept;
            kept_blocked += known == 1 ? 1 : 0;
          }
          ++checked;
        }
      }
    }
    // Most results were kept, blocked ones among them, and the epochs went on (nothing forgot).
    EXPECT_GT(kept, checked / 4);
    EXPECT_GT(kept_blocked, 1000U);
    EXPECT_EQ(highest_epoch, 40U);
  }
}

TEST(EdgeCheckCache, AnotherGridPolicyOrLayoutForgetsAndItsRecordsAreBounded) {
  auto map = std::make_shared<const CostMap>(test::emptyMap(100, 100, 0.2));
  const EdgeCheckCache::Layout layout{5, 0, 0, 20, 20};
  EdgeCheckCache cache;
  const auto plan = [&](const std::shared_ptr<const CostMap>& m, const UnknownCellPolicy& policy,
                        const EdgeCheckCache::Layout& l, std::size_t states = 6400) {
    cache.onMap(m, policy);
    cache.prepare(states, 100, 40, l);
  };
  plan(map, {}, layout);
  EXPECT_EQ(cache.epoch(), 1U);
  // The first plan on a layout keeps nothing; the next one does.
  cache.store(7, 99, {3, 3}, true);
  EXPECT_EQ(cache.lookup(7, 99, {3, 3}), -1);
  plan(map, {}, layout);
  EXPECT_EQ(cache.epoch(), 2U);
  EXPECT_EQ(cache.lookup(7, 99, {3, 3}), -1);
  cache.store(7, 99, {3, 3}, true);
  plan(map, {}, layout);
  EXPECT_EQ(cache.epoch(), 3U);
  EXPECT_EQ(cache.lookup(7, 99, {3, 3}), 1);
  EXPECT_EQ(cache.lookup(7, 98, {3, 3}), -1);
  // The same cells in another map object of the same grid: kept.
  auto same = std::make_shared<const CostMap>(*map);
  plan(same, {}, layout);
  EXPECT_EQ(cache.lookup(7, 99, {3, 3}), 1);
  // A lethal cell far away (beyond the reach of 40 cells): kept; near: not.
  CostMap far = *same;
  far.set(90, 90, cost::kLethal);
  plan(std::make_shared<const CostMap>(far), {}, layout);
  EXPECT_EQ(cache.lookup(7, 99, {3, 3}), 1);
  CostMap near = far;
  near.set(40, 40, cost::kLethal);
  auto near_map = std::make_shared<const CostMap>(near);
  plan(near_map, {}, layout);
  EXPECT_EQ(cache.lookup(7, 99, {3, 3}), -1);
  // Brush (not lethal) changes nothing a check reads.
  cache.store(7, 99, {3, 3}, false);
  CostMap brush = near;
  brush.set(5, 5, 120);
  plan(std::make_shared<const CostMap>(brush), {}, layout);
  EXPECT_EQ(cache.lookup(7, 99, {3, 3}), 0);
  const std::uint32_t epoch = cache.epoch();
  EXPECT_GT(epoch, 1U);
  // A policy, a layout, a state count, a grid: each forgets (its plan is a first one again; one
  // that kept would have gone on to the next epoch).
  plan(near_map, {UnknownCellPolicy::Kind::kLethal, 0}, layout);
  EXPECT_EQ(cache.epoch(), 1U);
  EXPECT_EQ(cache.lookup(7, 99, {3, 3}), -1);
  plan(near_map, {UnknownCellPolicy::Kind::kLethal, 0}, {5, 1, 0, 20, 20});
  EXPECT_EQ(cache.epoch(), 1U);
  plan(near_map, {UnknownCellPolicy::Kind::kLethal, 0}, {5, 1, 0, 20, 20}, 6401);
  EXPECT_EQ(cache.epoch(), 1U);
  plan(std::make_shared<const CostMap>(test::emptyMap(100, 101, 0.2)), {UnknownCellPolicy::Kind::kLethal, 0},
       {5, 1, 0, 20, 20}, 6401);
  EXPECT_EQ(cache.epoch(), 1U);
  plan(near_map, {UnknownCellPolicy::Kind::kLethal, 0}, {5, 1, 0, 20, 20}, 6401);
  EXPECT_EQ(cache.epoch(), 1U);
  plan(near_map, {UnknownCellPolicy::Kind::kLethal, 0}, {5, 1, 0, 20, 20}, 6401);
  EXPECT_EQ(cache.epoch(), 2U) << "the same again keeps";
  // Off: nothing answered, nothing kept.
  cache.store(7, 99, {3, 3}, true);
  cache.prepare(6401, 100, 40, {5, 1, 0, 20, 20}, false);
  cache.store(7, 99, {3, 3}, true);
  EXPECT_EQ(cache.lookup(7, 99, {3, 3}), -1);
  // What it keeps is bounded: a plan that touched more than kKeptRecordBytes of records leaves
  // the next one released pages.
  const std::size_t states = 2 * EdgeCheckCache::kKeptRecordBytes / (3 * sizeof(std::uint64_t));
  plan(map, {}, layout, states);
  plan(map, {}, layout, states);
  for (std::size_t s = 0; s < states; s += 64) cache.store(static_cast<std::uint32_t>(s), 1, {0, 0}, true);
  EXPECT_GT(cache.residentBytes(), EdgeCheckCache::kKeptRecordBytes);
  plan(map, {}, layout, states);
  EXPECT_EQ(cache.epoch(), 1U);
  EXPECT_LT(cache.residentBytes(), std::size_t{1} << 20);
  EXPECT_EQ(cache.lookup(0, 1, {0, 0}), -1);
}

TEST(TimeHeuristic, AnotherGoalOrGridStartsANewSearch) {
  const RobotModel robot = RobotModel::warthog();
  auto map = std::make_shared<const CostMap>(test::emptyMap(100, 100, 0.2));
  const LatticeMapData data(map, robot, UnknownCellPolicy{});
  TimeHeuristic h;
  h.reset(data, {10.0, 10.0}, 1.0, 1.0);
  EXPECT_EQ(h.lastReset(), TimeHeuristic::LastReset::kNew);
  const double before = h.at(20, 20);
  h.reset(data, {10.0, 10.0}, 1.0, 1.0);
  EXPECT_EQ(h.lastReset(), TimeHeuristic::LastReset::kKept);
  EXPECT_EQ(h.at(20, 20), before);
  h.reset(data, {12.0, 10.0}, 1.0, 1.0);
  EXPECT_EQ(h.lastReset(), TimeHeuristic::LastReset::kNew);
  h.reset(data, {12.0, 10.0}, 1.5, 1.0);
  EXPECT_EQ(h.lastReset(), TimeHeuristic::LastReset::kNew);
  // The same cells on a grid shifted by one cell: other values, a new search.
  auto shifted = std::make_shared<const CostMap>(test::emptyMap(100, 100, 0.2, 0.2, 0.0));
  const LatticeMapData on_shifted(shifted, robot, UnknownCellPolicy{});
  h.reset(on_shifted, {12.0, 10.0}, 1.5, 1.0);
  EXPECT_EQ(h.lastReset(), TimeHeuristic::LastReset::kNew);
  auto finer = std::make_shared<const CostMap>(test::emptyMap(100, 100, 0.1));
  const LatticeMapData on_finer(finer, robot, UnknownCellPolicy{});
  h.reset(on_finer, {5.0, 5.0}, 1.5, 1.0);
  EXPECT_EQ(h.lastReset(), TimeHeuristic::LastReset::kNew);
}

TEST(TimeHeuristic, TheStraightLineRaisesTheGridValueOnlyWhereItIsMore) {
  const RobotModel robot = RobotModel::warthog();
  CostMap map = test::emptyMap(200, 150, 0.2);
  test::fillBox(map, 18.0, 6.0, 19.0, 24.0, cost::kLethal);  // a wall the grid goes round
  test::fillBox(map, 4.0, 20.0, 12.0, 28.0, 120);            // brush the straight line ignores
  auto shared = std::make_shared<const CostMap>(map);
  const LatticeMapData data(shared, robot, UnknownCellPolicy{});
  const Vec2 goal{30.0, 15.0};
  TimeHeuristic grid;
  grid.setStraightLine(false);
  grid.reset(data, goal, 1.0, kOctileAdmissibleScale);
  TimeHeuristic both;
  both.reset(data, goal, 1.0, kOctileAdmissibleScale);
  int raised = 0;
  int kept = 0;
  for (int j = 0; j < map.height(); j += 7) {
    for (int i = 0; i < map.width(); i += 7) {
      const double g = grid.at(i, j);
      const double b = both.at(i, j);
      if (std::isinf(g)) {
        EXPECT_TRUE(std::isinf(b)) << i << "," << j;
        continue;
      }
      const double line = std::max(0.0, ((map.cellCenter(i, j) - goal).norm() - 1.0) / robot.max_speed);
      EXPECT_GE(b, g);
      EXPECT_LE(b, std::max(g, line)) << i << "," << j;  // never above either bound
      EXPECT_GE(b, std::max(g, line * (1.0 - 2e-4))) << i << "," << j;
      (b > g ? raised : kept) += 1;
    }
  }
  // In the open the straight line is the larger; behind the wall and across the brush the grid.
  EXPECT_GT(raised, 100);
  EXPECT_GT(kept, 20);
}

TEST(LatticeSearch, AMotionsFreeCostBoundsItsCostOnAnyTerrain) {
  const ControlSet controls = ControlSet::generate({});
  const RobotModel robot = RobotModel::warthog();
  const MotionTable table(controls, robot, 0.2);
  std::mt19937 rng(3);
  CostMap map = test::emptyMap(60, 60, 0.2);
  auto free_ground = std::make_shared<const CostMap>(map);
  for (int j = 0; j < map.height(); ++j) {
    for (int i = 0; i < map.width(); ++i) map.set(i, j, static_cast<std::uint8_t>(rng() % 253));
  }
  auto brush = std::make_shared<const CostMap>(map);
  const LatticeMapData on_free(free_ground, robot, UnknownCellPolicy{});
  const LatticeMapData on_brush(brush, robot, UnknownCellPolicy{});
  int checked = 0;
  for (int k = 0; k < kNumHeadings; ++k) {
    for (const Motion& m : table.forHeading(k)) {
      EXPECT_EQ(on_free.motionCost(m, 30, 30), static_cast<double>(m.free_cost));
      const double cost = on_brush.motionCost(m, 30, 30);
      if (std::isfinite(cost)) {
        EXPECT_GE(cost, static_cast<double>(m.free_cost));
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(LatticeSearch, AraStarAtEpsOneEqualsExhaustiveDijkstra) {
  ControlSetOptions o;
  const ControlSet controls = ControlSet::generate(o);
  const RobotModel robot = RobotModel::warthog();
  const MotionTable table(controls, robot, 0.2);
  int compared = 0;
  std::uint64_t total_grid = 0;
  std::uint64_t total_straight = 0;
  for (unsigned seed = 1; seed <= 8; ++seed) {
    std::mt19937 rng(seed);
    CostMap map = test::emptyMap(100, 100, 0.2);
    for (int k = 0; k < 8; ++k) {
      const double x = 4.0 + (rng() % 120) / 10.0;
      const double y = 4.0 + (rng() % 120) / 10.0;
      test::fillBox(map, x, y, x + 0.6 + (rng() % 10) / 10.0, y + 0.6 + (rng() % 10) / 10.0, cost::kLethal);
    }
    test::fillBox(map, 8.0, 0.0, 12.0, 20.0, static_cast<std::uint8_t>(60 + seed * 10));  // a slow band
    auto shared = std::make_shared<const CostMap>(map);
    const LatticeMapData data(shared, robot, UnknownCellPolicy{});
    const Pose2 goal{17.0, 16.0, 0.0};
    const CellIndex start_cell = map.worldToCell(2.1, 2.1);
    if (data.footprintBlocked(table.startFootprint(0), start_cell.i, start_cell.j) ||
        data.checker().inCollision(goal)) {
      continue;
    }
    const LatticeFrame frame = LatticeFrame::anchoredAt(map, 5, start_cell);
    const std::uint32_t start =
        frame.id((start_cell.i - frame.origin_i) / 5, (start_cell.j - frame.origin_j) / 5, 0);
    // With and without the straight line to the goal (both admissible: the same optimum).
    std::uint64_t expansions[2] = {0, 0};
    for (const bool straight : {false, true}) {
      TimeHeuristic h;
      h.setStraightLine(straight);
      h.reset(data, goal.position(), 0.8, kOctileAdmissibleScale);
      PlainLatticeGraph graph(frame, data, table, h, {goal, 0.8, 4.0});
      AraStar ara;
      const SearchResult astar = ara.search(graph, start, {3.0, 0.5, 1.0, true}, {});
      ZeroHeuristic zero{graph};
      AraStar dij;
      const SearchResult dijkstra = dij.search(zero, start, {1.0, 0.5, 1.0, true}, {});
      ASSERT_EQ(astar.found, dijkstra.found) << "seed " << seed;
      if (!dijkstra.found) break;
      if (straight) ++compared;
      EXPECT_NEAR(astar.cost, dijkstra.cost, 1e-6) << "seed " << seed << " straight line " << straight;
      EXPECT_LT(astar.expansions, dijkstra.expansions);
      expansions[straight ? 1 : 0] = astar.expansions;
    }
    total_grid += expansions[0];
    total_straight += expansions[1];
  }
  EXPECT_GE(compared, 5);
  EXPECT_LT(total_straight, total_grid) << "the straight line is tighter in the open";
}

}  // namespace
}  // namespace tseasl
