#include "tseasl/host/config.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace tseasl::host {
namespace {

Config parse(const std::string& text, std::vector<std::string>& errors) {
  return parseConfig(YAML::Load(text), "/base", errors);
}

bool mentions(const std::vector<std::string>& errors, const std::string& needle) {
  for (const auto& e : errors) {
    if (e.find(needle) != std::string::npos) return true;
  }
  return false;
}

TEST(Config, ParsesPluginsRobotsAndProfiles) {
  std::vector<std::string> errors;
  const Config c = parse(R"(
plugin_dirs: [plugins, /abs]
robots:
  warthog: {max_speed: 2.5, footprint: [[0.5, 0.4], [0.5, -0.4], [-0.5, -0.4], [-0.5, 0.4]]}
search_spaces:
  lattice: {plugin: state_lattice, lattice_spacing: 1.0, max_heading_change: 2, unknown_policy: lethal, eps_schedule: [3, 1]}
arbiters:
  baseline: {plugin: passthrough}
profiles:
  default: {search_space: lattice, arbiter: baseline, robot: warthog}
)",
                         errors);
  EXPECT_TRUE(errors.empty()) << errors.front();
  ASSERT_EQ(c.plugin_dirs.size(), 2U);
  EXPECT_EQ(c.plugin_dirs[0], std::filesystem::path("/base/plugins"));
  EXPECT_DOUBLE_EQ(c.robots.at("warthog").max_speed, 2.5);
  EXPECT_DOUBLE_EQ(c.robots.at("warthog").max_accel, RobotModel::warthog().max_accel);
  const auto& lattice = c.search_spaces.at("lattice");
  EXPECT_EQ(lattice.type, "state_lattice");
  EXPECT_EQ(std::get<double>(lattice.parameters.at("lattice_spacing")), 1.0);
  EXPECT_EQ(std::get<std::int64_t>(lattice.parameters.at("max_heading_change")), 2);
  EXPECT_EQ(std::get<std::string>(lattice.parameters.at("unknown_policy")), "lethal");
  EXPECT_EQ(std::get<std::vector<double>>(lattice.parameters.at("eps_schedule")).size(), 2U);
  EXPECT_EQ(c.profiles.at("default").search_space, "lattice");
}

TEST(Config, ScalarsAreTypedByYamlsOwnRulesAndQuotedOnesStayStrings) {
  const auto typed = [](const std::string& yaml) {
    plugin::ParameterValue v;
    EXPECT_TRUE(toParameterValue(YAML::Load(yaml), v)) << yaml;
    return v;
  };
  for (const char* yes : {"true", "True", "TRUE", "yes", "on"}) {
    const auto v = typed(yes);
    ASSERT_TRUE(std::holds_alternative<bool>(v)) << yes;
    EXPECT_TRUE(std::get<bool>(v)) << yes;
  }
  for (const char* no : {"false", "FALSE", "no", "off"}) {
    const auto v = typed(no);
    ASSERT_TRUE(std::holds_alternative<bool>(v)) << no;
    EXPECT_FALSE(std::get<bool>(v)) << no;
  }
  EXPECT_EQ(std::get<std::int64_t>(typed("16")), 16);
  EXPECT_EQ(std::get<std::int64_t>(typed("-3")), -3);
  EXPECT_DOUBLE_EQ(std::get<double>(typed("0.25")), 0.25);
  EXPECT_DOUBLE_EQ(std::get<double>(typed("1e3")), 1000.0);
  EXPECT_EQ(std::get<std::string>(typed("lethal")), "lethal");
  EXPECT_EQ(std::get<std::string>(typed("\"true\"")), "true") << "quoted: a string";
  EXPECT_EQ(std::get<std::string>(typed("'16'")), "16");
  const auto list = typed("[3, 1.5, 1]");
  ASSERT_TRUE(std::holds_alternative<std::vector<double>>(list));
  EXPECT_EQ(std::get<std::vector<double>>(list).size(), 3U);
}

TEST(Config, FootprintPaddingGrowsTheCheckedFootprintAndKeepsTheBody) {
  std::vector<std::string> errors;
  const Config c = parse(R"(
robots:
  padded: {footprint_padding: 0.1, footprint: [[0.5, 0.4], [0.5, -0.4], [-0.5, -0.4], [-0.5, 0.4]]}
  bad: {footprint_padding: -0.2}
)",
                         errors);
  ASSERT_EQ(errors.size(), 1U);
  EXPECT_TRUE(mentions(errors, "robots.bad.footprint_padding: must be between 0 and 1 m")) << errors.front();
  const RobotModel& r = c.robots.at("padded");
  EXPECT_DOUBLE_EQ(r.footprint_padding, 0.1);
  ASSERT_EQ(r.footprint.size(), 4U);
  EXPECT_NEAR(r.footprint[0].x(), 0.6, 1e-12);
  EXPECT_NEAR(r.footprint[0].y(), 0.5, 1e-12);
  EXPECT_NEAR(r.footprint[2].x(), -0.6, 1e-12);
  EXPECT_NEAR(r.footprint[2].y(), -0.5, 1e-12);
  const auto body = r.bodyFootprint();
  EXPECT_NEAR(body[1].x(), 0.5, 1e-12);
  EXPECT_NEAR(body[1].y(), -0.4, 1e-12);
}

TEST(Config, NamesEveryProblemWithItsKeyPath) {
  std::vector<std::string> errors;
  (void)parse(R"(
robots:
  bot: {max_speed: -1, wheels: 4}
search_spaces:
  lattice: {lattice_spacing: 1.0}
profiles:
  p: {search_space: nope, arbiter: missing, robot: bot}
extra: 1
)",
              errors);
  EXPECT_TRUE(mentions(errors, "robots.bot.wheels: unknown key"));
  EXPECT_TRUE(mentions(errors, "robots.bot: max_speed must be a positive number"));
  EXPECT_TRUE(mentions(errors, "search_spaces.lattice: missing 'plugin'"));
  EXPECT_TRUE(mentions(errors, "profiles.p.search_space: unknown id 'nope'"));
  EXPECT_TRUE(mentions(errors, "profiles.p.arbiter: unknown id 'missing'"));
  EXPECT_TRUE(mentions(errors, "extra: unknown key"));
}

TEST(Config, ReadsTheSkidSteerKeysAndNamesEveryBadOne) {
  std::vector<std::string> errors;
  const Config c = parse(R"(
robots:
  skid: {turn_in_place: false, max_yaw_accel: 2.5, reverse: {enabled: true, max_speed: 0.8, cost_factor: 3}}
  plain: {}
  fast_back: {reverse: {max_speed: 9}}
  cheap_back: {reverse: {cost_factor: 0.5}}
  typo: {reverse: {enabled: maybe, speed: 1}}
  flag: {turn_in_place: 3}
  scalar: {reverse: true}
  spin: {max_yaw_accel: 0}
)",
                         errors);
  const RobotModel& skid = c.robots.at("skid");
  EXPECT_FALSE(skid.turn_in_place);
  EXPECT_DOUBLE_EQ(skid.max_yaw_accel, 2.5);
  EXPECT_TRUE(skid.reverse.enabled);
  EXPECT_DOUBLE_EQ(skid.reverse.max_speed, 0.8);
  EXPECT_DOUBLE_EQ(skid.reverse.cost_factor, 3.0);
  // The Warthog's defaults: both on, reverse at most 1 m/s weighted by 2.
  const RobotModel& plain = c.robots.at("plain");
  EXPECT_TRUE(plain.turn_in_place);
  EXPECT_TRUE(plain.reverse.enabled);
  EXPECT_DOUBLE_EQ(plain.reverse.max_speed, 1.0);
  EXPECT_DOUBLE_EQ(plain.reverse.cost_factor, 2.0);
  EXPECT_TRUE(mentions(errors, "robots.fast_back: reverse.max_speed must be in (0, max_speed"));
  EXPECT_TRUE(mentions(errors, "robots.cheap_back: reverse.cost_factor must be in [1, 100]"));
  EXPECT_TRUE(mentions(errors, "robots.typo.reverse.enabled: must be true or false"));
  EXPECT_TRUE(mentions(errors, "robots.typo.reverse.speed: unknown key"));
  EXPECT_TRUE(mentions(errors, "robots.flag.turn_in_place: must be true or false"));
  EXPECT_TRUE(mentions(errors, "robots.scalar.reverse: must be a mapping"));
  EXPECT_TRUE(mentions(errors, "robots.spin: max_yaw_accel must be a positive number"));
  EXPECT_FALSE(mentions(errors, "robots.skid"));
  EXPECT_FALSE(mentions(errors, "robots.plain"));
}

TEST(Config, ReadsTheTerrainKeysInDegreesAndNamesEveryBadOne) {
  std::vector<std::string> errors;
  const Config c = parse(R"(
robots:
  hill: {terrain: {wheelbase: 1.0, track: 1.2, max_roll_deg: 15, max_pitch_deg: 18, traction: 0.5,
                   speed_knee: 0.3, min_speed: 0.4}}
  plain: {}
  flat_limit: {terrain: {max_roll_deg: 95}}
  no_grip: {terrain: {traction: 0}}
  typo: {terrain: {max_roll: 10}}
  knee: {terrain: {speed_knee: 1.0}}
)",
                         errors);
  const RobotModel& hill = c.robots.at("hill");
  EXPECT_DOUBLE_EQ(hill.terrain.wheelbase, 1.0);
  EXPECT_DOUBLE_EQ(hill.terrain.track, 1.2);
  EXPECT_NEAR(hill.terrain.max_roll, 15 * std::numbers::pi / 180, 1e-12);
  EXPECT_NEAR(hill.terrain.max_pitch, 18 * std::numbers::pi / 180, 1e-12);
  EXPECT_DOUBLE_EQ(hill.terrain.traction, 0.5);
  EXPECT_DOUBLE_EQ(hill.terrain.speed_knee, 0.3);
  EXPECT_DOUBLE_EQ(hill.terrain.min_speed, 0.4);
  // The Warthog's defaults: 20 degrees of roll, 25 of pitch.
  const RobotModel& plain = c.robots.at("plain");
  EXPECT_NEAR(plain.terrain.max_roll * 180 / std::numbers::pi, 20.0, 1e-9);
  EXPECT_NEAR(plain.terrain.max_pitch * 180 / std::numbers::pi, 25.0, 1e-9);
  EXPECT_TRUE(mentions(errors, "robots.flat_limit: terrain.max_roll must be between 0 and 90 degrees"));
  EXPECT_TRUE(mentions(errors, "robots.no_grip: terrain.traction must be a positive number"));
  EXPECT_TRUE(mentions(errors, "robots.typo.terrain.max_roll: unknown key"));
  EXPECT_TRUE(mentions(errors, "robots.knee: terrain.speed_knee must be in [0, 1)"));
  EXPECT_FALSE(mentions(errors, "robots.hill"));
  EXPECT_FALSE(mentions(errors, "robots.plain"));
}

TEST(Config, TheShippedDefaultConfigurationIsValid) {
  std::vector<std::string> errors;
  const Config c =
      loadConfigFile(std::filesystem::path(TSEASL_SOURCE_DIR) / "deploy/config/default.yaml", errors);
  EXPECT_TRUE(errors.empty()) << errors.front();
  for (const char* p : {"default", "keasl_baseline", "lattice_baseline", "tseasl_distance_threshold",
                        "tseasl_adaptive", "regional"}) {
    EXPECT_TRUE(c.profiles.contains(p)) << p;
  }
  EXPECT_EQ(c.search_spaces.at(c.profiles.at("default").search_space).type, "keasl");
  EXPECT_EQ(c.arbiters.at(c.profiles.at("default").arbiter).type, "tseasl_alpha");
}

TEST(Config, MissingAndMalformedFiles) {
  std::vector<std::string> errors;
  (void)loadConfigFile("/nonexistent/tseasl.yaml", errors);
  EXPECT_TRUE(mentions(errors, "no such file"));
}

}  // namespace
}  // namespace tseasl::host

namespace tseasl::host {
namespace {

TEST(Config, NodesOfTheWrongKindWhereNamesAreReadAreErrorsWithTheirPlace) {
  // Found by the config fuzzer: a mapping as a profile's key ("? {...}: ...") made yaml-cpp throw
  // out of the parser, and the server died on such a file instead of naming it.
  for (const char* text : {"profiles:\n  ? {a: 1}\n  : {search_space: k, arbiter: a, robot: w}\n",
                           "robots:\n  ? [1, 2]\n  : {}\n", "plugin_dirs: [[a, b]]\n",
                           "search_spaces:\n  k: {? {x: 1} : 2, plugin: state_lattice}\n"}) {
    std::vector<std::string> errors;
    EXPECT_NO_THROW((void)parseConfig(YAML::Load(text), "/", errors)) << text;
    ASSERT_FALSE(errors.empty()) << text;
    EXPECT_NE(errors.front().find("line"), std::string::npos) << errors.front();
  }
}

}  // namespace
}  // namespace tseasl::host
