#include "tseasl/core/costmap.hpp"
#include "test_support.hpp"
#include "tseasl/core/error.hpp"
#include "tseasl/core/map_ops.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace tseasl {
namespace {

TEST(GridInfo, RejectsBadGeometryNamingTheField) {
  GridInfo info;
  info.resolution = 0.0;
  info.width = 10;
  info.height = 10;
  EXPECT_NE(info.validate().find("resolution"), std::string::npos);
  info.resolution = std::nan("");
  EXPECT_NE(info.validate().find("resolution"), std::string::npos);
  info.resolution = 0.1;
  info.width = 0;
  EXPECT_NE(info.validate().find("width"), std::string::npos);
  info.width = 5;
  EXPECT_EQ(info.validate(), "");
  // UTM-sized origins are fine; one whose cell index from the frame's origin overflows is not.
  info.origin_x = 6.0e5;
  info.origin_y = 5.3e6;
  EXPECT_EQ(info.validate(), "");
  info.origin_y = -2.0e8;
  EXPECT_NE(info.validate().find("origin"), std::string::npos) << info.validate();
  info.origin_y = 0.0;
  info.resolution = 5000.0;
  EXPECT_NE(info.validate().find("resolution"), std::string::npos) << info.validate();
}

TEST(CostMap, WrongCellCountIsAnError) {
  GridInfo info{0.5, 4, 3, 0.0, 0.0, "map"};
  EXPECT_THROW(CostMap(info, std::vector<std::uint8_t>(11, 0)), Error);
  EXPECT_NO_THROW(CostMap(info, std::vector<std::uint8_t>(12, 0)));
}

TEST(CostMap, WorldCellConversionFollowsTheOriginConvention) {
  CostMap map = test::emptyMap(10, 20, 0.5, -2.0, 1.0);
  EXPECT_EQ(map.worldToCell(-2.0, 1.0), (CellIndex{0, 0}));
  EXPECT_EQ(map.worldToCell(-1.51, 1.49), (CellIndex{0, 0}));
  EXPECT_EQ(map.worldToCell(-1.5, 1.5), (CellIndex{1, 1}));
  EXPECT_EQ(map.worldToCell(-2.01, 1.0), (CellIndex{-1, 0}));
  EXPECT_DOUBLE_EQ(map.cellCenter(0, 0).x(), -1.75);
  EXPECT_DOUBLE_EQ(map.cellCenter(3, 2).y(), 2.25);
  EXPECT_TRUE(map.containsWorld(2.99, 10.99));
  EXPECT_FALSE(map.containsWorld(3.0, 5.0));
  EXPECT_FALSE(map.containsWorld(std::nan(""), 5.0));
}

TEST(CostMap, PatchesRoundTripAndBadPatchesNameTheProblem) {
  CostMap map = test::emptyMap(8, 6, 1.0);
  MapPatch p{2, 1, 3, 2, {1, 2, 3, 4, 5, 6}};
  map.applyPatch(p);
  EXPECT_EQ(map.at(2, 1), 1);
  EXPECT_EQ(map.at(4, 1), 3);
  EXPECT_EQ(map.at(2, 2), 4);
  const MapPatch back = map.extractPatch(2, 1, 3, 2);
  EXPECT_EQ(back.cells, p.cells);
  MapPatch outside{7, 5, 2, 2, {0, 0, 0, 0}};
  try {
    map.applyPatch(outside);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("does not fit"), std::string::npos);
  }
  MapPatch short_cells{0, 0, 2, 2, {0, 0, 0}};
  EXPECT_THROW(map.applyPatch(short_cells), Error);
}

TEST(Resample, NeverLosesAnObstacleAtAnyRatio) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    CostMap map = test::emptyMap(37, 29, 0.05);
    for (int k = 0; k < 15; ++k) {
      map.set(static_cast<int>(rng() % 37), static_cast<int>(rng() % 29), cost::kLethal);
    }
    for (const double r : {0.1, 0.2, 0.07, 0.03, 0.5}) {
      const CostMap out = resampleConservative(map, r);
      for (int j = 0; j < map.height(); ++j) {
        for (int i = 0; i < map.width(); ++i) {
          if (map.at(i, j) != cost::kLethal) continue;
          const auto c = map.cellCenter(i, j);
          const auto oc = out.worldToCell(c.x(), c.y());
          ASSERT_TRUE(out.inBounds(oc.i, oc.j));
          EXPECT_EQ(out.at(oc.i, oc.j), cost::kLethal)
              << "lost obstacle at " << i << "," << j << " for r=" << r;
        }
      }
      EXPECT_GE(out.info().widthMetres(), map.info().widthMetres() - 1e-9);
    }
  }
}

TEST(Resample, KeepsTheWorstKnownValueAndUnknownOnlyWhenAllUnknown) {
  CostMap map = test::emptyMap(4, 2, 0.1);
  map.set(0, 0, 30);
  map.set(1, 0, cost::kUnknown);
  map.set(2, 0, cost::kUnknown);
  map.set(3, 0, cost::kUnknown);
  map.set(2, 1, cost::kUnknown);
  map.set(3, 1, cost::kUnknown);
  const CostMap out = resampleConservative(map, 0.2);
  ASSERT_EQ(out.width(), 2);
  ASSERT_EQ(out.height(), 1);
  EXPECT_EQ(out.at(0, 0), 30);
  EXPECT_EQ(out.at(1, 0), cost::kUnknown);
}

TEST(DistanceField, MeasuresMetresToTheNearestLethalCell) {
  CostMap map = test::emptyMap(20, 10, 0.5);
  map.set(5, 5, cost::kLethal);
  map.set(15, 2, cost::kUnknown);
  const DistanceField df(map, UnknownCellPolicy{});
  EXPECT_FLOAT_EQ(df.at(5, 5), 0.0F);
  EXPECT_NEAR(df.at(8, 5), 1.5, 1e-3);
  EXPECT_NEAR(df.at(8, 9), 2.5, 1e-3);
  const DistanceField lethal_unknown(map, UnknownCellPolicy{UnknownCellPolicy::Kind::kLethal, 0});
  EXPECT_FLOAT_EQ(lethal_unknown.at(15, 2), 0.0F);
  const DistanceField none(test::emptyMap(5, 5, 1.0), UnknownCellPolicy{});
  EXPECT_TRUE(std::isinf(none.at(2, 2)));
}

TEST(DistanceField, ALazyFieldIsExactUpToItsReachAndInfiniteBeyond) {
  std::mt19937 rng(3);
  for (int round = 0; round < 4; ++round) {
    // Sizes that are and are not multiples of the tile, sparse and dense obstacles, unknown cells.
    const int w = round % 2 == 0 ? 150 : 128;
    const int h = round % 2 == 0 ? 97 : 192;
    auto map = std::make_shared<CostMap>(test::emptyMap(w, h, 0.2));
    const unsigned density = round < 2 ? 60 : 400;
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) {
        const unsigned x = static_cast<unsigned>(rng()) % density;
        if (x == 0) map->set(i, j, cost::kLethal);
        if (x == 1) map->set(i, j, cost::kUnknown);
      }
    }
    for (const auto policy : {UnknownCellPolicy{}, UnknownCellPolicy{UnknownCellPolicy::Kind::kLethal, 0}}) {
      const DistanceField exact(*map, policy);
      for (const double reach : {0.5, 1.3, 3.0}) {
        const DistanceField lazy(std::shared_ptr<const CostMap>(map), policy, reach);
        EXPECT_EQ(lazy.tilesComputed(), 0U);
        for (int j = 0; j < h; ++j) {
          for (int i = 0; i < w; ++i) {
            const float e = exact.at(i, j);
            const float l = lazy.at(i, j);
            if (static_cast<double>(e) <= reach) {
              ASSERT_EQ(l, e) << i << "," << j << " reach " << reach;
            } else {
              ASSERT_TRUE(std::isinf(l)) << i << "," << j << " exact " << e << " reach " << reach;
            }
          }
        }
        EXPECT_EQ(lazy.tilesComputed(), lazy.tileCount());
      }
    }
  }
}

TEST(DistanceField, ALazyFieldComputesOnlyTheTilesRead) {
  auto map = std::make_shared<CostMap>(test::emptyMap(2000, 2000, 0.2));
  map->set(1000, 1000, cost::kLethal);
  const DistanceField lazy(std::shared_ptr<const CostMap>(map), UnknownCellPolicy{}, 1.5);
  EXPECT_NEAR(lazy.at(1003, 1004), 1.0, 1e-6);
  lazy.ensure(990, 990, 1010, 1010);
  EXPECT_LE(lazy.tilesComputed(), 4U);
  EXPECT_LT(lazy.residentBytes(), std::size_t{2} << 20);  // of 16 MB written out
}

}  // namespace
}  // namespace tseasl
