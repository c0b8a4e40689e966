// The adapter's conversions of occupancy grids and their updates to the service's cost maps,
// and its configuration file.
#include "tseasl/warthog/adapter.hpp"
#include "tseasl/warthog/grid_conversion.hpp"

#include "tseasl/core/error.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

namespace tseasl::warthog {
namespace {

GridData grid(double ox, double oy, std::vector<std::int8_t> data, std::uint32_t w, std::uint32_t h) {
  GridData g;
  g.frame = "odom";
  g.resolution = 0.5;
  g.width = w;
  g.height = h;
  g.origin_x = ox;
  g.origin_y = oy;
  g.data = std::move(data);
  return g;
}

TEST(AdapterConversion, OccupancyValuesMapOntoCostmapCosts) {
  EXPECT_EQ(occupancyToCost(-1), cost::kUnknown);
  EXPECT_EQ(occupancyToCost(0), cost::kFree);
  EXPECT_EQ(occupancyToCost(100), cost::kLethal);
  EXPECT_EQ(occupancyToCost(99), cost::kInscribed);
  EXPECT_EQ(occupancyToCost(1), 1);
  EXPECT_EQ(occupancyToCost(98), 252);
  for (int v = 1; v < 98; ++v) {
    EXPECT_LT(occupancyToCost(static_cast<std::int8_t>(v)), occupancyToCost(static_cast<std::int8_t>(v + 1)));
  }
  EXPECT_THROW((void)occupancyToCost(101), Error);
  EXPECT_THROW((void)occupancyToCost(-2), Error);
}

TEST(AdapterConversion, EachGridBringsItsOwnOriginAndUnknownCells) {
  const CostMap a = fromGrid(grid(-10.0, -5.0, {-1, 0, 100, 50}, 2, 2));
  EXPECT_DOUBLE_EQ(a.info().origin_x, -10.0);
  EXPECT_DOUBLE_EQ(a.info().origin_y, -5.0);
  EXPECT_EQ(a.info().frame_id, "odom");
  EXPECT_EQ(a.at(0, 0), cost::kUnknown);
  EXPECT_EQ(a.at(0, 1), cost::kLethal);
  // The rolling window moved 1.5 m east: the same cells now lie elsewhere in the world.
  const CostMap b = fromGrid(grid(-8.5, -5.0, {-1, 0, 100, 50}, 2, 2));
  EXPECT_DOUBLE_EQ(b.info().origin_x, -8.5);
  EXPECT_NEAR(b.cellCenter(0, 1).x(), a.cellCenter(0, 1).x() + 1.5, 1e-12);
  EXPECT_TRUE(b.containsWorld(-7.6, -4.9));
  EXPECT_FALSE(a.containsWorld(-7.6, -4.9));
}

TEST(AdapterConversion, BadGridsAreRefusedWithTheField) {
  auto rotated = grid(0, 0, {0, 0, 0, 0}, 2, 2);
  rotated.origin_yaw = 0.5;
  try {
    (void)fromGrid(rotated);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("origin.orientation"), std::string::npos) << e.what();
  }
  try {
    (void)fromGrid(grid(0, 0, {0, 0, 0}, 2, 2));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("data"), std::string::npos) << e.what();
  }
  auto zero = grid(0, 0, {}, 0, 2);
  EXPECT_THROW((void)fromGrid(zero), Error);
}

TEST(AdapterConversion, UpdatesBecomePatchesOfTheLastGrid) {
  const CostMap base = fromGrid(grid(0, 0, std::vector<std::int8_t>(12, 0), 4, 3));
  GridUpdateData u;
  u.frame = "odom";
  u.x = 1;
  u.y = 1;
  u.width = 2;
  u.height = 2;
  u.data = {100, -1, 99, 10};
  const MapPatch p = fromGridUpdate(u, base.info());
  EXPECT_EQ(p.x, 1);
  EXPECT_EQ(p.y, 1);
  EXPECT_EQ(p.cells, (std::vector<std::uint8_t>{cost::kLethal, cost::kUnknown, cost::kInscribed,
                                                occupancyToCost(10)}));
  CostMap applied = base;
  applied.applyPatch(p);
  EXPECT_EQ(applied.at(1, 1), cost::kLethal);
  EXPECT_EQ(applied.at(2, 1), cost::kUnknown);
  EXPECT_EQ(applied.at(0, 0), cost::kFree);
  u.x = 3;  // 3 + 2 > 4 columns
  EXPECT_THROW((void)fromGridUpdate(u, base.info()), Error);
  u.x = 1;
  u.data.pop_back();
  EXPECT_THROW((void)fromGridUpdate(u, base.info()), Error);
}

TEST(AdapterConversion, TheRegionalMapCoversRobotAndGoalAndKeepsWhatWasSeen) {
  RegionalMap region(5.0);
  // A 4 m x 4 m window at (0, 0); the goal 30 m east.
  CostMap window = fromGrid(grid(0.0, 0.0, std::vector<std::int8_t>(64, 0), 8, 8));
  window.set(3, 3, cost::kLethal);
  ASSERT_TRUE(region.cover({Vec2{2.0, 2.0}, Vec2{30.0, 2.0}}, window.info()));
  const CostMap& m = *region.map();
  EXPECT_LE(m.info().origin_x, -3.0 + 1e-9);
  EXPECT_GE(m.info().origin_x + m.info().widthMetres(), 35.0 - 1e-9);
  EXPECT_TRUE(m.containsWorld(30.0, 2.0));
  const auto first = region.paste(window);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->width * first->height, 64) << "the whole window was new";
  const auto cell = [&](double x, double y) {
    const auto c = region.map()->worldToCell(x, y);
    return region.map()->at(c.i, c.j);
  };
  EXPECT_EQ(cell(1.75, 1.75), cost::kLethal);
  EXPECT_EQ(cell(20.0, 2.0), cost::kUnknown) << "not seen yet";
  // The window rolls 1 m east; its west column is now unknown to it, but the region remembers.
  CostMap moved = fromGrid(grid(1.0, 0.0, std::vector<std::int8_t>(64, -1), 8, 8));
  moved.set(7, 0, cost::kLethal);  // a new tree at (4.75, 0.25)
  EXPECT_FALSE(region.cover({Vec2{3.0, 2.0}, Vec2{30.0, 2.0}}, moved.info())) << "still covered";
  const auto second = region.paste(moved);
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(second->width * second->height, 1) << "only the new tree changed";
  EXPECT_EQ(cell(4.75, 0.25), cost::kLethal);
  EXPECT_EQ(cell(1.75, 1.75), cost::kLethal) << "what was seen stays";
  // A goal outside the region grows it, keeping the cells.
  EXPECT_TRUE(region.cover({Vec2{3.0, 2.0}, Vec2{30.0, 40.0}}, moved.info()));
  EXPECT_TRUE(region.map()->containsWorld(30.0, 40.0));
  EXPECT_EQ(cell(4.75, 0.25), cost::kLethal);
}

TEST(AdapterConversion, ElevationImagesBecomeTheGroundOfTheRegionalMap) {
  const CostMap window = fromGrid(grid(10.0, 10.0, std::vector<std::int8_t>(6, 0), 3, 2));
  const auto image = [](std::vector<float> z, std::string encoding = "32FC1", bool bigendian = false) {
    ImageData m;
    m.frame = "odom";
    m.width = 3;
    m.height = 2;
    m.encoding = std::move(encoding);
    m.bigendian = bigendian;
    m.step = 12;
    m.data.resize(24);
    for (std::size_t k = 0; k < z.size() && k < 6; ++k) {
      std::array<std::uint8_t, 4> b{};
      std::memcpy(b.data(), &z[k], 4);
      if (bigendian) std::reverse(b.begin(), b.end());
      std::memcpy(m.data.data() + 4 * k, b.data(), 4);
    }
    return m;
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto z = elevationFromImage(image({1, 2, 3, 4, nan, 6}), window.info());
  ASSERT_EQ(z.size(), 6U);
  EXPECT_EQ(z[3], 4.0F);
  EXPECT_TRUE(std::isnan(z[4]));
  EXPECT_EQ(elevationFromImage(image({1, 2, 3, 4, 5, 6}, "32FC1", true), window.info())[5], 6.0F)
      << "big-endian";
  EXPECT_THROW((void)elevationFromImage(image({1, 2, 3, 4, 5, 6}, "16UC1"), window.info()), Error);
  EXPECT_THROW(
      (void)elevationFromImage(image({1, 2, 3, 4, 5, std::numeric_limits<float>::infinity()}), window.info()),
      Error);
  ImageData small = image({1, 2, 3, 4, 5, 6});
  small.data.resize(20);
  EXPECT_THROW((void)elevationFromImage(small, window.info()), Error);
  // Into the regional map: the block that changed carries it, a NaN never erases what was seen,
  // and growing the region keeps it.
  RegionalMap region(1.0);
  ASSERT_TRUE(region.cover({Vec2{11.0, 10.5}}, window.info()));
  (void)region.paste(window);
  const auto patch = region.pasteElevation(window.info(), z);
  ASSERT_TRUE(patch.has_value());
  EXPECT_EQ(patch->elevation.size(), patch->cells.size());
  ASSERT_TRUE(region.map()->hasElevation());
  const CellIndex c = region.map()->worldToCell(11.25, 10.75);  // window cell (2, 1)... value 6
  EXPECT_EQ(region.map()->elevationAtCell(c.i, c.j), 6.0F);
  (void)region.pasteElevation(window.info(), std::vector<float>(6, nan));
  EXPECT_EQ(region.map()->elevationAtCell(c.i, c.j), 6.0F);
  ASSERT_TRUE(region.cover({Vec2{30.0, 30.0}}, window.info()));
  const CellIndex moved = region.map()->worldToCell(11.25, 10.75);
  EXPECT_EQ(region.map()->elevationAtCell(moved.i, moved.j), 6.0F);
}

TEST(AdapterConversion, TheConfigNamesUnknownKeysAndBadValues) {
  const auto dir = std::filesystem::temp_directory_path() / "tseasl-adapter-config";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "ok.yaml") << "server: \"10.0.0.2:50051\"\ntrack: true\nplanning_rate_hz: 2\n";
  const AdapterConfig c = loadAdapterConfig(dir / "ok.yaml");
  EXPECT_EQ(c.server, "10.0.0.2:50051");
  EXPECT_TRUE(c.track);
  EXPECT_DOUBLE_EQ(c.planning_rate_hz, 2.0);
  EXPECT_EQ(c.odometry_topic, "/odometry/filtered");
  std::ofstream(dir / "bad.yaml") << "odometry: /odom\n";
  try {
    (void)loadAdapterConfig(dir / "bad.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("odometry: unknown key"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "range.yaml") << "max_speed: 50\n";
  EXPECT_THROW((void)loadAdapterConfig(dir / "range.yaml"), Error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tseasl::warthog
