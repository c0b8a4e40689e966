#include "tseasl/core/map_io.hpp"
#include "test_support.hpp"
#include "tseasl/core/error.hpp"

#include <gtest/gtest.h>

#include <fstream>

namespace tseasl {
namespace {
namespace fs = std::filesystem;

// map_server's published ground truth for testmap.png (OccupancyGrid values, row-major, the
// lower-left cell first).
constexpr int kTestmapContent[100] = {
    0,   0,   0,   0,   0, 0, 0,   0,   0,   0, 100, 100, 100, 100, 0, 0, 100, 100, 100, 0,
    100, 100, 100, 100, 0, 0, 100, 100, 100, 0, 100, 0,   0,   0,   0, 0, 0,   0,   0,   0,
    100, 0,   0,   0,   0, 0, 0,   0,   0,   0, 100, 0,   0,   0,   0, 0, 100, 100, 0,   0,
    100, 0,   0,   0,   0, 0, 100, 100, 0,   0, 100, 0,   0,   0,   0, 0, 100, 100, 0,   0,
    100, 0,   0,   0,   0, 0, 100, 100, 0,   0, 100, 0,   0,   0,   0, 0, 0,   0,   0,   0,
};

TEST(RosMap, TestmapMatchesMapServersGroundTruth) {
  const CostMap map = loadRosMap(test::sharedData("ros_maps/testmap.yaml"));
  EXPECT_EQ(map.width(), 10);
  EXPECT_EQ(map.height(), 10);
  EXPECT_DOUBLE_EQ(map.resolution(), 0.1);
  EXPECT_DOUBLE_EQ(map.info().origin_x, 2.0);
  EXPECT_DOUBLE_EQ(map.info().origin_y, 3.0);
  for (int k = 0; k < 100; ++k) {
    EXPECT_EQ(map.cells()[static_cast<std::size_t>(k)], occupancyToCost(kTestmapContent[k])) << "cell " << k;
  }
}

/// An independent reading of a binary PGM with the trinary rule, as the oracle for big maps.
struct PgmCounts {
  int width = 0, height = 0;
  std::size_t occupied = 0, free = 0, unknown = 0;
  std::vector<std::uint8_t> pixels;
};
PgmCounts readPgm(const fs::path& path, bool negate, double occ, double free) {
  std::ifstream in(path, std::ios::binary);
  std::string magic;
  in >> magic;
  auto skip = [&in] {
    while (in.peek() == '#' || std::isspace(in.peek())) {
      if (in.peek() == '#') {
        std::string line;
        std::getline(in, line);
      } else {
        in.get();
      }
    }
  };
  PgmCounts c;
  int maxval = 0;
  skip();
  in >> c.width;
  skip();
  in >> c.height;
  skip();
  in >> maxval;
  in.get();
  c.pixels.resize(static_cast<std::size_t>(c.width) * static_cast<std::size_t>(c.height));
  in.read(reinterpret_cast<char*>(c.pixels.data()), static_cast<std::streamsize>(c.pixels.size()));
  for (const auto v : c.pixels) {
    const double scaled = 255.0 * v / maxval;
    const double p = negate ? scaled / 255.0 : (255.0 - scaled) / 255.0;
    if (p > occ) {
      ++c.occupied;
    } else if (p < free) {
      ++c.free;
    } else {
      ++c.unknown;
    }
  }
  return c;
}

struct RealMap {
  const char* yaml;
  const char* pgm;
  bool negate;
  double occ, free, res, ox, oy;
};

class RealRosMaps : public ::testing::TestWithParam<RealMap> {};

TEST_P(RealRosMaps, LoadWithTheRightGeometryAndCellClasses) {
  const RealMap m = GetParam();
  const CostMap map = loadRosMap(test::sharedData(std::string("ros_maps/") + m.yaml));
  const PgmCounts expect =
      readPgm(test::sharedData(std::string("ros_maps/") + m.pgm), m.negate, m.occ, m.free);
  EXPECT_EQ(map.width(), expect.width);
  EXPECT_EQ(map.height(), expect.height);
  EXPECT_DOUBLE_EQ(map.resolution(), m.res);
  EXPECT_DOUBLE_EQ(map.info().origin_x, m.ox);
  EXPECT_DOUBLE_EQ(map.info().origin_y, m.oy);
  std::size_t lethal = 0, free = 0, unknown = 0;
  for (const auto v : map.cells()) {
    lethal += v == cost::kLethal;
    free += v == cost::kFree;
    unknown += v == cost::kUnknown;
  }
  EXPECT_EQ(lethal, expect.occupied);
  EXPECT_EQ(free, expect.free);
  EXPECT_EQ(unknown, expect.unknown);
  // The image's top row is the map's highest row.
  const std::size_t w = static_cast<std::size_t>(expect.width);
  const std::uint8_t top_left = expect.pixels[0];
  const double p = m.negate ? top_left / 255.0 : (255.0 - top_left) / 255.0;
  const std::uint8_t expected = p > m.occ ? cost::kLethal : (p < m.free ? cost::kFree : cost::kUnknown);
  EXPECT_EQ(map.at(0, map.height() - 1), expected);
  (void)w;
}

INSTANTIATE_TEST_SUITE_P(
    SharedData, RealRosMaps,
    ::testing::Values(RealMap{"100by100_10.yaml", "100by100_10.pgm", true, 0.65, 0.196, 0.05, 0.0, 0.0},
                      RealMap{"100by100_15.yaml", "100by100_15.pgm", true, 0.65, 0.196, 0.05, 0.0, 0.0},
                      RealMap{"depot.yaml", "depot.pgm", false, 0.65, 0.25, 0.05, -7.14, -7.83},
                      RealMap{"warehouse.yaml", "warehouse.pgm", false, 0.65, 0.1, 0.03, -15.1, -25.0}));

TEST(RosMap, ForestMapsCoverAboutTheirStatedFraction) {
  const CostMap map = loadRosMap(test::sharedData("ros_maps/100by100_10.yaml"));
  std::size_t lethal = 0;
  for (const auto v : map.cells()) lethal += v == cost::kLethal;
  const double fraction = static_cast<double>(lethal) / static_cast<double>(map.cells().size());
  EXPECT_GT(fraction, 0.05);
  EXPECT_LT(fraction, 0.15);
}

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tseasl_map_io_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void writePgm(const std::string& name, int w, int h, const std::vector<std::uint8_t>& px) {
    std::ofstream out(dir_ / name, std::ios::binary);
    out << "P5\n" << w << " " << h << "\n255\n";
    out.write(reinterpret_cast<const char*>(px.data()), static_cast<std::streamsize>(px.size()));
  }
  void writeYaml(const std::string& name, const std::string& body) { std::ofstream(dir_ / name) << body; }
  fs::path dir_;
};

TEST_F(TempDir, ModesNegateAndThresholds) {
  // One row: black, dark gray, mid gray, light gray, white. With negate 0, p = (255 - v) / 255:
  // 0 -> 1.0, 60 -> 0.76 occupied; 128 -> 0.50, 200 -> 0.216 unknown; 255 -> 0 free.
  writePgm("row.pgm", 5, 1, {0, 60, 128, 200, 255});
  writeYaml("trinary.yaml",
            "image: row.pgm\nresolution: 0.5\norigin: [1, 2, 0]\nnegate: 0\noccupied_thresh: "
            "0.65\nfree_thresh: 0.196\n");
  const CostMap tri = loadRosMap(dir_ / "trinary.yaml");
  EXPECT_EQ(tri.cells(), (std::vector<std::uint8_t>{254, 254, 255, 255, 0}));
  writeYaml("negate.yaml",
            "image: row.pgm\nresolution: 0.5\norigin: [1, 2, 0]\nnegate: 1\noccupied_thresh: "
            "0.65\nfree_thresh: 0.196\n");
  const CostMap neg = loadRosMap(dir_ / "negate.yaml");
  // With negate 1, p = v / 255: 0 free, 60 -> 0.235 unknown, 128 unknown, 200 and 255 occupied.
  EXPECT_EQ(neg.cells(), (std::vector<std::uint8_t>{0, 255, 255, 254, 254}));
  writeYaml("scale.yaml",
            "image: row.pgm\nmode: scale\nresolution: 0.5\norigin: [1, 2, 0]\nnegate: 0\noccupied_thresh: "
            "0.65\nfree_thresh: 0.196\n");
  const CostMap sc = loadRosMap(dir_ / "scale.yaml");
  EXPECT_EQ(sc.at(0, 0), cost::kLethal);
  EXPECT_GT(sc.at(2, 0), 0);
  EXPECT_LT(sc.at(2, 0), cost::kInscribed);
  EXPECT_EQ(sc.at(4, 0), cost::kFree);
  writePgm("raw.pgm", 4, 1, {0, 50, 100, 255});
  writeYaml("raw.yaml", "image: raw.pgm\nmode: raw\nresolution: 0.5\norigin: [0, 0, 0]\nnegate: 0\n");
  const CostMap raw = loadRosMap(dir_ / "raw.yaml");
  EXPECT_EQ(raw.cells(), (std::vector<std::uint8_t>{0, occupancyToCost(50), 254, 255}));
}

TEST_F(TempDir, SaveAndLoadRoundTripsEveryCellClass) {
  CostMap map = test::emptyMap(6, 3, 0.2, -1.0, 4.0);
  map.set(0, 0, cost::kLethal);
  map.set(1, 0, cost::kUnknown);
  map.set(2, 1, cost::kInscribed);
  map.set(3, 2, occupancyToCost(40));
  saveRosMap(map, dir_ / "saved.yaml");
  const CostMap back = loadRosMap(dir_ / "saved.yaml");
  EXPECT_EQ(back.info(), map.info());
  EXPECT_EQ(back.cells(), map.cells());
}

TEST_F(TempDir, MalformedFilesNameTheProblem) {
  auto expectError = [](const fs::path& p, const std::string& needle) {
    try {
      (void)loadRosMap(p);
      ADD_FAILURE() << "no error for " << p;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expectError(dir_ / "missing.yaml", "no such file");
  writeYaml("bad.yaml", "image: [unclosed\n");
  expectError(dir_ / "bad.yaml", "malformed YAML");
  writeYaml("nores.yaml", "image: x.pgm\norigin: [0, 0, 0]\n");
  expectError(dir_ / "nores.yaml", "resolution");
  writeYaml("negres.yaml", "image: x.pgm\nresolution: -1\norigin: [0, 0, 0]\n");
  expectError(dir_ / "negres.yaml", "resolution");
  writeYaml("noimg.yaml", "image: x.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n");
  expectError(dir_ / "noimg.yaml", "not found");
  writeYaml("mode.yaml", "image: x.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nmode: fancy\n");
  expectError(dir_ / "mode.yaml", "mode");
}

TEST(MovingAi, MapsLoadWithTopRowAtTheTop) {
  const CostMap map = loadMovingAiMap(test::sharedData("movingai/arena2.map"));
  EXPECT_EQ(map.width(), 281);
  EXPECT_EQ(map.height(), 209);
  EXPECT_DOUBLE_EQ(map.resolution(), 1.0);
  const auto queries = loadMovingAiScenario(test::sharedData("movingai/arena2.map.scen"));
  ASSERT_FALSE(queries.empty());
  for (const auto& q : queries) {
    const CellIndex s = movingAiToCell(map, q.start_x, q.start_y);
    EXPECT_EQ(map.at(s.i, s.j), cost::kFree)
        << "scenario start on an obstacle: " << q.start_x << "," << q.start_y;
  }
}

TEST(MovingAi, UnreachableQueriesAreMarked) {
  const auto queries = loadMovingAiScenario(test::sharedData("movingai/rmtst01.map.scen"));
  int unreachable = 0;
  for (const auto& q : queries) unreachable += q.expectsUnreachable() ? 1 : 0;
  EXPECT_EQ(unreachable, 2);
}

}  // namespace
}  // namespace tseasl
