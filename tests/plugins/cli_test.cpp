// The tseasl CLI as a user runs it: planning with JSON output and a picture, Moving AI checks,
// and one-line errors with a non-zero exit for bad input.
#include "test_support.hpp"
#include "tseasl/core/forest.hpp"
#include "tseasl/core/map_io.hpp"
#include "tseasl/core/terrain.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include <fstream>

namespace tseasl {
namespace {
namespace fs = std::filesystem;

class Cli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("tseasl_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    ForestOptions o;
    o.width_m = 40;
    o.height_m = 40;
    o.seed = 9;
    o.keep_clear = {{4, 4, 3}, {35, 35, 3}, {1.5, 20, 3}, {30, 20, 3}};
    saveRosMap(generateForest(o), dir_ / "forest.yaml");
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static test::CommandResult tseasl(const std::string& args) {
    return test::run(test::binary("tseasl").string() + " " + args);
  }
  static fs::path dir_;
};
fs::path Cli::dir_;

TEST_F(Cli, PlanPrintsJsonWithTheDocumentedFieldsAndDrawsAPicture) {
  const auto png = dir_ / "plan.png";
  const auto r = tseasl("plan --map " + (dir_ / "forest.yaml").string() +
                        " --start 4,4,0 --goal 35,35,0 --json --show-search --png " + png.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(test::lastLine(r.output));
  EXPECT_EQ(j["status"], "ok");
  for (const char* key :
       {"duration_s", "length_m", "first_solution_ms", "planning_ms", "expansions", "collision_free"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_TRUE(j["collision_free"].get<bool>());
  EXPECT_GT(j["duration_s"].get<double>(), j["length_m"].get<double>() / 2.0);  // max speed 2 m/s
  EXPECT_GT(j["length_m"].get<double>(), std::hypot(31.0, 31.0) - 1.5);
  EXPECT_LE(j["first_solution_ms"].get<double>(), j["planning_ms"].get<double>());
  ASSERT_TRUE(fs::exists(png));
  EXPECT_GT(fs::file_size(png), 1000U);
}

TEST_F(Cli, PlanOnElevationReportsTheAttitudeAgainstTheRobotsLimits) {
  // The ground rises 12 degrees towards +x under the forest: a climb, within the limits.
  ElevationGrid ground;
  ground.info.resolution = 0.5;
  ground.info.width = 100;
  ground.info.height = 100;
  for (int j = 0; j < 100; ++j)
    for (int i = 0; i < 100; ++i)
      ground.z.push_back(static_cast<float>(std::tan(12.0 * M_PI / 180.0) * (i + 0.5) * 0.5));
  saveElevation(ground, dir_ / "slope.yaml");
  for (const char* space : {"keasl", "state_lattice"}) {
    const auto r = tseasl(
        "plan --map " + (dir_ / "forest.yaml").string() + " --elevation " + (dir_ / "slope.yaml").string() +
        " --start 4,4,0 --goal 35,35,0 --json --json-trajectory " + "--search-space " + space);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto j = nlohmann::json::parse(test::lastLine(r.output));
    EXPECT_TRUE(j["elevation"].get<bool>());
    EXPECT_GT(j["max_pitch_deg"].get<double>(), 4.0) << space;
    EXPECT_LT(j["max_pitch_deg"].get<double>(), 13.0) << space;
    EXPECT_TRUE(j["attitude_ok"].get<bool>());
    // Driven under the robot's own limits it is no slower than planned: KEASL plans inside them
    // (attitude_margin), the lattice slows on its slope costs.
    EXPECT_GT(j["ground_duration_s"].get<double>(), 0.0);
    EXPECT_LE(j["ground_duration_s"].get<double>(), j["duration_s"].get<double>() * 1.001) << space;
    const auto& fields = j["trajectory"]["fields"];
    EXPECT_NE(std::find(fields.begin(), fields.end(), "pitch"), fields.end());
  }
  const auto plain =
      tseasl("plan --map " + (dir_ / "forest.yaml").string() + " --start 4,4,0 --goal 35,35,0 --json");
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_TRUE(nlohmann::json::parse(test::lastLine(plain.output))["attitude_ok"].is_null()) << "no elevation";
  const auto missing = tseasl("plan --map " + (dir_ / "forest.yaml").string() + " --elevation " +
                              (dir_ / "none.yaml").string() + " --start 4,4,0 --goal 35,35,0");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("none.yaml"), std::string::npos) << missing.output;
}

TEST_F(Cli, PlanReportsReverseMetresAndTurnsInPlaceOfABoxedInStart) {
  // 1.2 m from the west edge facing it: the plan turns in place or backs away first.
  const auto r = tseasl("plan --map " + (dir_ / "forest.yaml").string() +
                        " --start 1.2,20,3.14159 --goal 30,20,0 --json --json-trajectory --png " +
                        (dir_ / "boxed.png").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(test::lastLine(r.output));
  ASSERT_TRUE(j.contains("reverse_m"));
  ASSERT_TRUE(j.contains("turns_in_place"));
  EXPECT_GT(j["reverse_m"].get<double>() + j["turns_in_place"].get<int>(), 0.0);
  EXPECT_GE(j["cost_s"].get<double>(), j["duration_s"].get<double>() - 1e-9) << "reverse time weighs more";
  const auto& fields = j["trajectory"]["fields"];
  const auto direction = std::find(fields.begin(), fields.end(), "direction");
  ASSERT_NE(direction, fields.end());
  const auto column = static_cast<std::size_t>(direction - fields.begin());
  int moves_back_or_turns = 0;
  for (const auto& p : j["trajectory"]["points"]) moves_back_or_turns += p.at(column) != "forward" ? 1 : 0;
  EXPECT_GT(moves_back_or_turns, 0);
  // With a forward-only robot there is no way out.
  std::ofstream(dir_ / "fwd.yaml") << "robots:\n  old: {turn_in_place: false, reverse: {enabled: false}}\n"
                                      "search_spaces:\n  lattice: {plugin: state_lattice}\n";
  const auto f = tseasl("plan --map " + (dir_ / "forest.yaml").string() +
                        " --start 1.2,20,3.14159 --goal 30,20,0 --json --config " +
                        (dir_ / "fwd.yaml").string() + " --robot old --search-space lattice");
  EXPECT_EQ(f.exit_code, 1) << f.output;
  EXPECT_EQ(nlohmann::json::parse(test::lastLine(f.output))["status"], "no_path");
}

TEST_F(Cli, PlanSummaryAndConfigAndOverrides) {
  std::ofstream(dir_ / "cfg.yaml") << "robots:\n  bot: {max_speed: 1.0}\nsearch_spaces:\n  coarse: {plugin: "
                                      "state_lattice, lattice_spacing: 1.0}\n";
  const auto r =
      tseasl("plan --map " + (dir_ / "forest.yaml").string() + " --start 4,4,0 --goal 35,35,0 --config " +
             (dir_ / "cfg.yaml").string() + " --search-space coarse --set eps_initial=2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(test::lastLine(r.output));
  EXPECT_EQ(j["search_space"], "coarse");
  EXPECT_GT(j["duration_s"].get<double>(), j["length_m"].get<double>() / 1.0);  // the config's 1 m/s robot
  EXPECT_EQ(j["solutions"][0]["eps"], 2.0);
  const auto text = tseasl("plan --map " + (dir_ / "forest.yaml").string() + " --start 4,4,0 --goal 35,35,0");
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.output.find("duration"), std::string::npos);
  EXPECT_NE(text.output.find("expansions"), std::string::npos);
}

TEST_F(Cli, BadInputGivesAOneLineErrorAndANonZeroExit) {
  const std::string map = (dir_ / "forest.yaml").string();
  std::ofstream(dir_ / "broken.yaml") << "image: [nope\n";
  struct Case {
    std::string args;
    std::string needle;
  };
  const std::vector<Case> cases = {
      {"plan --map /nonexistent.yaml --start 1,1,0 --goal 2,2,0", "no such file"},
      {"plan --map " + (dir_ / "broken.yaml").string() + " --start 1,1,0 --goal 2,2,0", "malformed YAML"},
      {"plan --map " + map + " --start -3,4,0 --goal 35,35,0", "off the map"},
      {"plan --map " + map + " --start 4,4,0 --goal 99,35,0", "off the map"},
      {"plan --map " + map + " --start 4,4 --goal 35,35,0", "x,y,yaw"},
      {"plan --map " + map + " --start 4,4,0 --goal 35,35,0 --search-space nope", "plugin 'nope' not found"},
      {"plan --map " + map + " --start 4,4,0 --goal 35,35,0 --set lattice_spacin=2",
       "unknown parameter 'lattice_spacin'"},
      {"plan --map " + map + " --start 4,4,0 --goal 35,35,0 --config /nonexistent/cfg.yaml", "no such file"},
  };
  for (const auto& c : cases) {
    const auto r = tseasl(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.needle), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
}

TEST_F(Cli, PlanReportsInCollisionStartsAndGoals) {
  CostMap map = test::emptyMap(100, 100, 0.2);
  test::fillBox(map, 8, 8, 12, 12, cost::kLethal);
  saveRosMap(map, dir_ / "box.yaml");
  auto r = tseasl("plan --map " + (dir_ / "box.yaml").string() + " --start 10,10,0 --goal 18,18,0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("start (10, 10, 0) is in collision"), std::string::npos) << r.output;
  r = tseasl("plan --map " + (dir_ / "box.yaml").string() + " --start 2,2,0 --goal 10,10,0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("goal (10, 10, 0) is in collision"), std::string::npos) << r.output;
}

TEST_F(Cli, ScenCheckEndsWithTheCountLine) {
  const auto r = tseasl("scen-check " + test::sharedData("movingai/rmtst01.map").string() + " " +
                        test::sharedData("movingai/rmtst01.map.scen").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(test::lastLine(r.output), "470 passed, 0 failed");
  // A scenario whose lengths are wrong fails, with a non-zero exit.
  std::ifstream in(test::sharedData("movingai/arena2.map.scen"));
  std::ofstream out(dir_ / "wrong.scen");
  std::string line;
  int n = 0;
  while (std::getline(in, line) && n < 6) {
    if (n > 0 && n % 2 == 0) line = line.substr(0, line.rfind('\t')) + "\t12345.0";
    out << line << "\n";
    ++n;
  }
  out.close();
  const auto bad = tseasl("scen-check " + test::sharedData("movingai/arena2.map").string() + " " +
                          (dir_ / "wrong.scen").string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_EQ(test::lastLine(bad.output), "3 passed, 2 failed");
}

TEST_F(Cli, PluginsListsTheStateLatticeWithItsParameters) {
  const auto r = tseasl("plugins");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("state_lattice (search space, ABI"), std::string::npos);
  EXPECT_NE(r.output.find("lattice_spacing (double, default 1)"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace tseasl
