// Plans that must not change by accident, compared with recorded files: both lattices on a fixed
// query set on seeded forests and on Nav2's 100by100_10 forest (every 10th point, the last one and
// the totals).
//  - tests/data/forward_only_golden.json: the forward-only Warthog (no turns in place, no
//    reverse), recorded before the lattices learnt those motions (commit 30e30d6): a profile that
//    turns both options off plans as it did.
//  - tests/data/skid_steer_golden.json: the skid-steer Warthog (both on), on flat maps (no
//    elevation), recorded before KEASL learnt terrain: without an elevation layer it plans as it did.
//
// Re-recording (only when a change is meant to alter these plans, and say so in the commit):
//   TSEASL_WRITE_GOLDEN=1 build/bin/tseasl_plugin_tests --gtest_filter='GoldenPlans*'
// writes the files into the source tree's tests/data/.
// Both were recorded before the heuristic took the straight line to the goal as well
// (straight_line_heuristic): they are planned with it off. With it on, the state lattice, whose
// graph the heuristic does not shape, still finds plans of the recorded (optimal) costs; KEASL's
// adaptations are chosen by the heuristic, so its plans move.
#include "test_support.hpp"
#include "tseasl/core/evaluation.hpp"
#include "tseasl/core/forest.hpp"
#include "tseasl/core/map_io.hpp"
#include "tseasl/core/map_ops.hpp"
#include "tseasl/host/plugin_loader.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>

namespace tseasl {
namespace {

constexpr std::size_t kPointStride = 10;

struct GoldenQuery {
  std::string map;
  Pose2 start;
  Pose2 goal;
};

std::shared_ptr<const CostMap> goldenForest(std::uint64_t seed) {
  ForestOptions o;
  o.width_m = 60.0;
  o.height_m = 60.0;
  o.tree_cover = 0.07;
  o.seed = seed;
  return std::make_shared<const CostMap>(generateForest(o));
}

/// `count` queries on `map` whose start and goal footprints are free and whose straight 3 m ahead
/// of the start is free, drawn from `seed`, starts at a random heading.
std::vector<GoldenQuery> drawQueries(const std::string& name, const std::shared_ptr<const CostMap>& map,
                                     std::size_t count, std::uint64_t seed, double min_d, double max_d) {
  const CollisionChecker checker(map, RobotModel::warthog(), UnknownCellPolicy{});
  SeededRandom rng(seed);
  std::vector<GoldenQuery> out;
  const double w = map->info().widthMetres();
  const double h = map->info().heightMetres();
  while (out.size() < count) {
    const Pose2 s{rng.uniform(3.0, w - 3.0), rng.uniform(3.0, h - 3.0), rng.uniform(-M_PI, M_PI)};
    const Pose2 g{rng.uniform(3.0, w - 3.0), rng.uniform(3.0, h - 3.0), 0.0};
    const double d = std::hypot(g.x - s.x, g.y - s.y);
    if (d < min_d || d > max_d || checker.inCollision(s) || checker.inCollision(g)) continue;
    bool ahead_free = true;
    for (double a = 0.1; a <= 3.0 && ahead_free; a += 0.1)
      ahead_free = !checker.inCollision({s.x + a * std::cos(s.yaw), s.y + a * std::sin(s.yaw), s.yaw});
    if (ahead_free) out.push_back({name, s, g});
  }
  return out;
}

class GoldenPlans : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    maps_ = new std::map<std::string, std::shared_ptr<const CostMap>>();
    queries_ = new std::vector<GoldenQuery>();
    for (std::uint64_t seed : {21U, 22U}) {
      const std::string name = "forest" + std::to_string(seed);
      (*maps_)[name] = goldenForest(seed);
      for (auto& q : drawQueries(name, (*maps_)[name], 6, seed, 20.0, 50.0)) queries_->push_back(q);
    }
    const CostMap raw = loadRosMap(test::sharedData("ros_maps/100by100_10.yaml"));
    (*maps_)["100by100_10"] = std::make_shared<const CostMap>(resampleConservative(raw, 0.2));
    for (auto& q : drawQueries("100by100_10", (*maps_)["100by100_10"], 12, 7, 30.0, 90.0))
      queries_->push_back(q);
  }
  static void TearDownTestSuite() {
    delete maps_;
    delete queries_;
  }

  static nlohmann::json planAll(const std::string& type, const RobotModel& robot,
                                bool straight_line = false) {
    host::PluginLoader loader({test::pluginDir()});
    auto space = loader.createSearchSpace(type);
    // Run to eps = 1 whatever the machine's speed, so that the plans do not depend on it.
    const auto st =
        space->configure(robot, {{"time_budget_ms", 3.6e6}, {"straight_line_heuristic", straight_line}});
    EXPECT_TRUE(st.ok()) << st.toString();
    auto ctx = host::makeContext(space);
    nlohmann::json out = nlohmann::json::array();
    for (const auto& q : *queries_) {
      plugin::PlanResult r;
      const auto pst = ctx->plan({maps_->at(q.map), {q.start, 0.0}, q.goal, false, {}}, {}, r);
      EXPECT_TRUE(pst.ok()) << pst.toString();
      nlohmann::json j{{"map", q.map},
                       {"found", r.found},
                       {"cost", r.cost},
                       {"points", r.trajectory.size()},
                       {"length", r.trajectory.length()}};
      nlohmann::json pts = nlohmann::json::array();
      for (std::size_t k = 0; k < r.trajectory.size(); ++k) {
        if (k % kPointStride != 0 && k + 1 != r.trajectory.size()) continue;
        const auto& p = r.trajectory.points[k];
        pts.push_back({k, p.x, p.y, p.yaw, p.kappa, p.s, p.v, p.t});
        if (p.direction != Direction::kForward) pts.back().push_back(static_cast<int>(p.direction));
      }
      j["samples"] = pts;
      out.push_back(j);
    }
    return out;
  }

  static inline std::map<std::string, std::shared_ptr<const CostMap>>* maps_ = nullptr;
  static inline std::vector<GoldenQuery>* queries_ = nullptr;

  /// Plans both lattices for `robot` and compares them with (or, with TSEASL_WRITE_GOLDEN set,
  /// records them in) tests/data/<file>.
  static void compare(const RobotModel& robot, const std::string& file) {
    nlohmann::json now{{"state_lattice", planAll("state_lattice", robot)},
                       {"keasl", planAll("keasl", robot)}};
    const auto path = test::sourceDir() / "tests/data" / file;
    if (std::getenv("TSEASL_WRITE_GOLDEN") != nullptr) {
      // One query a line: small, and a diff shows which plan changed.
      std::ofstream out(path);
      out << "{\n";
      for (const char* type : {"state_lattice", "keasl"}) {
        out << " \"" << type << "\": [\n";
        for (std::size_t q = 0; q < now[type].size(); ++q)
          out << "  " << now[type][q].dump() << (q + 1 < now[type].size() ? ",\n" : "\n");
        out << " ]" << (std::string(type) == "keasl" ? "\n" : ",\n");
      }
      out << "}\n";
      GTEST_SKIP() << "recorded " << path;
    }
    std::ifstream in(path);
    ASSERT_TRUE(in) << path << " is missing";
    const nlohmann::json golden = nlohmann::json::parse(in);
    for (const char* type : {"state_lattice", "keasl"}) {
      const auto& g = golden.at(type);
      const auto& n = now.at(type);
      ASSERT_EQ(g.size(), n.size()) << type;
      for (std::size_t q = 0; q < g.size(); ++q) {
        SCOPED_TRACE(std::string(type) + " query " + std::to_string(q) + " on " +
                     g[q]["map"].get<std::string>());
        ASSERT_EQ(g[q]["found"], n[q]["found"]);
        EXPECT_NEAR(g[q]["cost"].get<double>(), n[q]["cost"].get<double>(), 1e-9);
        ASSERT_EQ(g[q]["points"], n[q]["points"]);
        EXPECT_NEAR(g[q]["length"].get<double>(), n[q]["length"].get<double>(), 1e-9);
        const auto& gs = g[q]["samples"];
        const auto& ns = n[q]["samples"];
        ASSERT_EQ(gs.size(), ns.size());
        for (std::size_t k = 0; k < gs.size(); ++k) {
          ASSERT_EQ(gs[k][0], ns[k][0]);
          for (std::size_t f = 1; f < gs[k].size(); ++f) {
            ASSERT_NEAR(gs[k][f].get<double>(), ns[k][f].get<double>(), 1e-9)
                << "point " << gs[k][0] << " field " << f;
          }
        }
      }
    }
  }
};

TEST_F(GoldenPlans, BothLatticesPlanTodaysTrajectoriesWithTheOptionsOff) {
  compare(RobotModel::warthog().forwardOnly(), "forward_only_golden.json");
}

TEST_F(GoldenPlans, BothLatticesPlanTheSkidSteerTrajectoriesOfFlatMapsAsRecorded) {
  compare(RobotModel::warthog(), "skid_steer_golden.json");
}

// The straight line only raises the heuristic where it stays below every motion's time: the
// state lattice's optimal costs do not move (an overestimate would prune the optimum).
TEST_F(GoldenPlans, TheStraightLineLeavesTheStateLatticesOptimalCostsAsRecorded) {
  for (const auto& [robot, file] :
       {std::pair{RobotModel::warthog().forwardOnly(), "forward_only_golden.json"},
        std::pair{RobotModel::warthog(), "skid_steer_golden.json"}}) {
    const nlohmann::json now = planAll("state_lattice", robot, true);
    std::ifstream in(test::sourceDir() / "tests/data" / file);
    ASSERT_TRUE(in) << file << " is missing";
    const nlohmann::json recorded = nlohmann::json::parse(in);
    const auto& golden = recorded.at("state_lattice");
    ASSERT_EQ(golden.size(), now.size()) << file;
    for (std::size_t q = 0; q < golden.size(); ++q) {
      SCOPED_TRACE(std::string(file) + " query " + std::to_string(q));
      ASSERT_EQ(golden[q]["found"], now[q]["found"]);
      if (golden[q]["found"]) {
        EXPECT_NEAR(golden[q]["cost"].get<double>(), now[q]["cost"].get<double>(), 1e-6);
      }
    }
  }
}

}  // namespace
}  // namespace tseasl
