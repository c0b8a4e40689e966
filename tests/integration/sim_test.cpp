// The simulated robot: deterministic worlds and sensing, occlusion, exact patches, and short
// closed-loop runs through a real server (the sim, and the stability experiment's outputs).

#include "integration_support.hpp"

#include "tseasl/core/evaluation.hpp"
#include "tseasl/core/terrain.hpp"
#include "tseasl/sim/records.hpp"
#include "tseasl/sim/robot_run.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace tseasl::test {
namespace {

TEST(SimWorld, GenerationAndSensingAreDeterministicForASeed) {
  auto a = sim::forestScenario(17, 60.0, 0.06, 140);
  auto b = sim::forestScenario(17, 60.0, 0.06, 140);
  ASSERT_EQ(a.world.cells(), b.world.cells());
  EXPECT_NE(a.world.cells(), sim::forestScenario(18, 60.0, 0.06, 140).world.cells());
  sim::World wa(a.world, 20.0), wb(b.world, 20.0);
  for (const Vec2& p : {Vec2{5.0, 30.0}, Vec2{12.0, 31.0}, Vec2{20.0, 28.0}}) {
    auto pa = wa.observe(p);
    auto pb = wb.observe(p);
    ASSERT_EQ(pa.has_value(), pb.has_value());
    if (pa) {
      EXPECT_EQ(pa->x, pb->x);
      EXPECT_EQ(pa->cells, pb->cells);
    }
  }
  EXPECT_EQ(wa.known().cells(), wb.known().cells());
}

TEST(SimWorld, ATreeHidesWhatIsBehindIt) {
  CostMap truth = emptyMap(150, 100, 0.2);
  fillBox(truth, 9.0, 9.0, 11.0, 11.0, cost::kLethal);    // a 2 m trunk
  fillBox(truth, 14.0, 9.8, 14.4, 10.2, cost::kLethal);   // a sapling behind it
  fillBox(truth, 14.0, 15.8, 14.4, 16.2, cost::kLethal);  // one in plain view
  sim::World world(truth, 20.0);
  ASSERT_TRUE(world.observe({5.0, 10.0}).has_value());
  const auto known = [&](double x, double y) {
    const auto c = world.known().worldToCell(x, y);
    return world.known().at(c.i, c.j);
  };
  EXPECT_EQ(known(9.1, 10.0), cost::kLethal) << "the trunk's near face is seen";
  EXPECT_EQ(known(12.5, 10.0), cost::kUnknown) << "the shadow behind the trunk";
  EXPECT_EQ(known(14.2, 10.0), cost::kUnknown) << "the sapling behind the trunk";
  EXPECT_EQ(known(14.2, 16.0), cost::kLethal) << "the sapling in view";
  EXPECT_EQ(known(8.0, 16.0), cost::kFree);
  EXPECT_EQ(known(26.0, 10.0), cost::kUnknown) << "beyond the range";
}

TEST(SimWorld, ANoisySensorMisjudgesTerrainAnewEachScanButNeverAnObstacle) {
  CostMap truth = emptyMap(150, 100, 0.2);
  fillBox(truth, 0.0, 0.0, 30.0, 10.0, 100);              // brush, the south half
  fillBox(truth, 14.0, 14.0, 16.0, 16.0, cost::kLethal);  // a trunk, in view
  const sim::SensorNoise noise{20.0, 7};
  sim::World a(truth, 40.0, noise), b(truth, 40.0, noise), other_seed(truth, 40.0, {20.0, 8});
  const Vec2 at{5.0, 12.0};
  std::vector<CostMap> scans;
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(a.observe(at).has_value()) << "scan " << k << " re-measures the terrain in view";
    (void)b.observe(at);
    scans.push_back(a.known());
  }
  (void)other_seed.observe(at);
  EXPECT_EQ(a.known().cells(), b.known().cells()) << "the same seed measures the same";
  EXPECT_NE(other_seed.known().cells(), scans[0].cells());
  EXPECT_NE(scans[1].cells(), scans[2].cells()) << "each scan draws anew";

  double sum = 0.0, sum2 = 0.0;
  int brush = 0, trunk = 0, trunk_exact = 0;
  for (int j = 0; j < truth.height(); ++j) {
    for (int i = 0; i < truth.width(); ++i) {
      const std::uint8_t seen = scans[2].at(i, j);
      if (seen == cost::kUnknown) continue;
      if (truth.at(i, j) == cost::kLethal) {
        ++trunk;
        trunk_exact += seen == cost::kLethal ? 1 : 0;
      } else {
        EXPECT_LT(seen, cost::kInscribed) << "terrain is never seen as an obstacle, cell " << i << "," << j;
        if (truth.at(i, j) == 100) {
          ++brush;
          sum += seen - 100.0;
          sum2 += (seen - 100.0) * (seen - 100.0);
        }
      }
    }
  }
  ASSERT_GT(brush, 5000);
  EXPECT_GT(trunk, 0);
  EXPECT_EQ(trunk_exact, trunk) << "obstacles are seen as they are";
  const double mean = sum / brush, sd = std::sqrt(sum2 / brush - mean * mean);
  EXPECT_NEAR(mean, 0.0, 1.0) << "unbiased away from the cost limits";
  EXPECT_NEAR(sd, 20.0, 1.0);

  sim::World exact(truth, 40.0);
  (void)exact.observe(at);
  EXPECT_FALSE(exact.observe(at).has_value()) << "an exact sensor sees nothing new from the same spot";
}

TEST(SimWorld, APatchCarriesExactlyTheChangedCells) {
  auto sc = sim::forestScenario(5, 80.0, 0.08, 140);
  sim::World world(sc.world, 20.0);
  (void)world.observe({5.0, 40.0});
  for (const Vec2& p : {Vec2{9.0, 40.0}, Vec2{14.0, 42.0}, Vec2{30.0, 40.0}}) {
    const CostMap before = world.known();
    const auto patch = world.observe(p);
    ASSERT_TRUE(patch.has_value());
    CostMap replay = before;
    replay.applyPatch(*patch);
    EXPECT_EQ(replay.cells(), world.known().cells()) << "the patch brings the old map to the new one";
    // Minimal: every edge row and column of the patch holds a changed cell.
    const auto changed = [&](int i, int j) { return before.at(i, j) != world.known().at(i, j); };
    bool left = false, right = false, bottom = false, top = false;
    for (int j = patch->y; j < patch->y + patch->height; ++j) {
      left |= changed(patch->x, j);
      right |= changed(patch->x + patch->width - 1, j);
    }
    for (int i = patch->x; i < patch->x + patch->width; ++i) {
      bottom |= changed(i, patch->y);
      top |= changed(i, patch->y + patch->height - 1);
    }
    EXPECT_TRUE(left && right && bottom && top);
  }
  EXPECT_FALSE(world.observe({30.0, 40.0}).has_value()) << "nothing new from the same place";
}

TEST(SimRecovery, ARobotAtTheEndOfABendingPocketBacksUpTheWayItCame) {
  // It drove east, then round a left bend of radius 2.5 m to face north, and the pocket ends
  // there: the map is free only where its footprint (and 0.2 m) has been.
  std::vector<Pose2> driven;
  for (double x = 4.0; x < 10.0; x += 0.1) driven.push_back({x, 10.0, 0.0});
  for (double t = 0.0; t <= M_PI / 2.0 + 1e-9; t += 0.04) {
    driven.push_back({10.0 + 2.5 * std::sin(t), 12.5 - 2.5 * std::cos(t), t});
  }
  const RobotModel robot = RobotModel::warthog();
  CostMap known = emptyMap(125, 125, 0.2);
  for (int j = 0; j < known.height(); ++j) {
    for (int i = 0; i < known.width(); ++i) {
      const Vec2 c = known.cellCenter(i, j);
      const bool swept = std::any_of(driven.begin(), driven.end(), [&](const Pose2& p) {
        const Vec2 d = c - p.position();
        const double along = std::cos(p.yaw) * d.x() + std::sin(p.yaw) * d.y();
        const double across = -std::sin(p.yaw) * d.x() + std::cos(p.yaw) * d.y();
        return std::abs(along) <= 0.96 && std::abs(across) <= 0.89;
      });
      known.set(i, j, swept ? cost::kFree : cost::kLethal);
    }
  }
  const Pose2 at = driven.back();
  sim::RunOptions o;
  UnknownCellPolicy lethal_unknown;
  lethal_unknown.kind = UnknownCellPolicy::Kind::kLethal;
  const CollisionChecker check(std::make_shared<const CostMap>(known), robot, lethal_unknown);
  const Pose2 straight_back{at.x, at.y - o.recovery_back_up_m, at.yaw};
  ASSERT_TRUE(check.inCollision(straight_back)) << "straight back would hit the pocket's wall";

  std::vector<double> tried;
  const sim::Recovery r = sim::planRecovery(known, robot, at, {30.0, 10.0, 0.0}, o, tried, driven);
  ASSERT_EQ(r.kind, "back_up") << "no turn in place is clear in the pocket";
  ASSERT_GE(r.retraced, 2u);
  // It passes through every pose of the way it came that it undoes, in reverse order, reversing at
  // the back-up speed (the robot drove there at 2 m/s, 0.1 m per step), and none is in collision.
  const double step_m = o.recovery_back_up_speed * o.step_s;
  std::size_t next = driven.size() - 2;  // the pose before the one it stands in
  Pose2 previous = at;
  double backed = 0.0;
  for (const Pose2& p : r.poses) {
    EXPECT_FALSE(check.inCollision(p));
    const double step = (p.position() - previous.position()).norm();
    EXPECT_LE(step, step_m + 1e-9);
    backed += step;
    if (p.x == driven[next].x && p.y == driven[next].y && p.yaw == driven[next].yaw) --next;
    previous = p;
  }
  EXPECT_EQ(next, driven.size() - 1 - r.retraced) << "every pose undone was passed through";
  const Pose2& end = driven[driven.size() - r.retraced];
  EXPECT_NEAR(r.poses.back().x, end.x, 1e-9);
  EXPECT_NEAR(r.poses.back().y, end.y, 1e-9);
  EXPECT_GE(backed, o.recovery_back_up_m);
  EXPECT_LT(backed, o.recovery_back_up_m + 0.2);
  EXPECT_LT(r.poses.back().yaw, at.yaw - 0.3) << "part of the bend undone";

  // Where it has come from nowhere (the run's first pose), it backs up straight, here into the
  // straight part of the pocket.
  const std::vector<Pose2> just_here{driven[30]};
  const sim::Recovery straight =
      sim::planRecovery(known, robot, driven[30], {1.0, 10.0, M_PI}, o, tried, just_here);
  ASSERT_EQ(straight.kind, "back_up");
  EXPECT_EQ(straight.retraced, 0u);
  EXPECT_NEAR(straight.poses.back().x, driven[30].x - o.recovery_back_up_m, 1e-9);
}

TEST(SimRecovery, ATurnInPlaceNeverEndsWithinTheClearanceOfATree) {
  // Facing north, with the goal due east: the turn it prefers is a right turn to face east. One
  // tree cell is placed where the body clears it all through that turn and 3 m ahead, but the
  // turn would end with the footprint closer than the 0.1 m clearance to it.
  const RobotModel robot = RobotModel::warthog();
  const Pose2 goal{30.0, 10.0, 0.0};
  Pose2 at{10.0, 10.0, M_PI / 2.0};
  sim::RunOptions o;
  RobotModel padded = robot;
  padded.padFootprint(o.planner_padding_m);
  UnknownCellPolicy lethal_unknown;
  lethal_unknown.kind = UnknownCellPolicy::Kind::kLethal;
  std::optional<CostMap> grazing;
  // Where the robot stands within its cell decides which cells its corners reach.
  for (int offset = 0; offset < 100 && !grazing; ++offset) {
    at.x = 10.0 + 0.02 * (offset % 10);
    at.y = 10.0 + 0.02 * (offset / 10);
    for (int j = 40; j < 60 && !grazing; ++j) {
      for (int i = 40; i < 60 && !grazing; ++i) {
        CostMap known = emptyMap(100, 100, 0.2);
        known.set(i, j, cost::kLethal);
        const auto map = std::make_shared<const CostMap>(known);
        const CollisionChecker body(map, robot, lethal_unknown), clearance(map, padded, lethal_unknown);
        bool clear = true;
        for (double yaw = at.yaw; yaw >= -1e-9 && clear; yaw -= 0.01)
          clear = !body.inCollision({at.x, at.y, yaw});
        for (double a = 0.0; a <= o.recovery_clear_ahead_m && clear; a += 0.05)
          clear = !body.inCollision({at.x + a, at.y, 0.0});
        if (clear && clearance.inCollision({at.x, at.y, 0.0})) grazing = known;
      }
    }
  }
  ASSERT_TRUE(grazing.has_value()) << "a cell the turn clears but ends too close to";

  std::vector<double> tried;
  const sim::Recovery r = sim::planRecovery(*grazing, robot, at, goal, o, tried, {at});
  ASSERT_EQ(r.kind, "turn");
  EXPECT_GT(angleDistance(r.poses.back().yaw, 0.0), 0.1) << "not the turn that ends grazing the tree";
  const CollisionChecker clearance(std::make_shared<const CostMap>(*grazing), padded, lethal_unknown);
  EXPECT_FALSE(clearance.inCollision(r.poses.back()));

  o.planner_padding_m = 0.0;
  tried.clear();
  const sim::Recovery bare = sim::planRecovery(*grazing, robot, at, goal, o, tried, {at});
  ASSERT_EQ(bare.kind, "turn");
  EXPECT_LT(angleDistance(bare.poses.back().yaw, 0.0), 1e-6) << "without the clearance it would turn east";
}

TEST(SimClosedLoop, ARobotReachesItsGoalThroughTheServerAndRendersItsCycles) {
  ServerProcess server(defaultConfig());
  ASSERT_TRUE(server.running()) << server.startError();
  const auto dir = scratchDir("sim-run");
  const auto out = run(binary("tseasl-sim").string() + " --server " + server.address() +
                       " --profile default --seed 3 --size 60 --tree-cover 0.05 --render " +
                       (dir / "png").string() + " --csv " + (dir / "cycles.csv").string());
  EXPECT_EQ(out.exit_code, 0) << out.output;
  EXPECT_NE(out.output.find("reached the goal"), std::string::npos) << out.output;
  std::ifstream csv(dir / "cycles.csv");
  std::string line;
  int rows = -1;
  while (std::getline(csv, line)) ++rows;
  EXPECT_GT(rows, 10);
  int pngs = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "png"))
    pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, rows) << "one picture per cycle";
  std::filesystem::remove_all(dir);
}

TEST(SimClosedLoop, RealTimePacesEachRobotAtOneCyclePerPeriod) {
  ServerProcess server(defaultConfig());
  ASSERT_TRUE(server.running()) << server.startError();
  const auto dir = scratchDir("sim-real-time");
  constexpr int kCycles = 6;
  constexpr double kPeriod = 0.25;
  const auto t0 = std::chrono::steady_clock::now();
  const auto out =
      run(binary("tseasl-sim").string() + " --server " + server.address() +
          " --profile default --seed 3 --size 60 --real-time --cycle-period " + std::to_string(kPeriod) +
          " --max-cycles " + std::to_string(kCycles) + " --csv " + (dir / "cycles.csv").string());
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto rows = readCsv(dir / "cycles.csv");
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(kCycles)) << out.output;
  // The first request goes at once, each next one a period after the one before (or at once
  // when its answer came later): the run lasts at least the periods between them.
  EXPECT_GE(elapsed, (kCycles - 1) * kPeriod) << out.output;
  std::filesystem::remove_all(dir);
}

TEST(SimClosedLoop, ReusingAcrossCyclesChangesNothingButTheTimings) {
  // The stability experiment's configuration (searches cut by expansions, never by time, so a run
  // is the same run anywhere), and the same with reuse_heuristic and reuse_edge_checks off in
  // every search space.
  const auto dir = scratchDir("sim-reuse");
  const auto reuse_off = dir / "no-reuse.yaml";
  {
    std::ifstream in(sourceDir() / "bench/stability/experiment.yaml");
    std::ofstream out(reuse_off);
    int edited = 0;
    for (std::string line; std::getline(in, line);) {
      out << line << "\n";
      if (line == "    plugin: keasl" || line == "    plugin: state_lattice") {
        out << "    reuse_heuristic: false\n";
        if (line == "    plugin: keasl") out << "    reuse_edge_checks: false\n";
        ++edited;
      }
    }
    ASSERT_GT(edited, 0);
  }
  ServerProcess with_reuse(sourceDir() / "bench/stability/experiment.yaml");
  ServerProcess without(reuse_off);
  ASSERT_TRUE(with_reuse.running()) << with_reuse.startError();
  ASSERT_TRUE(without.running()) << without.startError();
  const auto drive = [&](const ServerProcess& server, const std::string& name, const std::string& profile,
                         int seed, bool hills) {
    const auto csv = dir / (name + ".csv");
    const auto out = run(binary("tseasl-sim").string() + " --server " + server.address() + " --profile " +
                         profile + " --seed " + std::to_string(seed) + (hills ? " --hills" : "") +
                         " --size 60 --max-cycles 45 --max-expansions 30000 --quiet --csv " + csv.string());
    EXPECT_EQ(out.exit_code, 0) << out.output;
    return readCsv(csv);
  };
  // The timings, the replica's id (another server), and how the heuristic began and what the
  // planner keeps (which the reuse changes) are all that may differ.
  const std::set<std::string> timings{"plan_ms", "cycle_ms",  "round_trip_ms",
                                      "server",  "heuristic", "context_bytes"};
  int cycles = 0;
  int repaired_or_kept = 0;
  struct Run {
    std::string profile;
    int seed;
    bool hills;
  };
  for (const auto& [profile, seed, hills] :
       std::vector<Run>{{"tseasl_0.95", 4, false}, {"keasl_baseline", 8, false}, {"tseasl_0.95", 2, true}}) {
    const auto a = drive(with_reuse, "reuse-" + profile, profile, seed, hills);
    const auto b = drive(without, "fresh-" + profile, profile, seed, hills);
    ASSERT_EQ(a.size(), b.size()) << profile;
    ASSERT_GT(a.size(), 10U) << profile;
    for (std::size_t k = 0; k < a.size(); ++k) {
      for (const auto& [column, value] : a[k]) {
        if (timings.count(column) != 0) continue;
        ASSERT_EQ(value, b[k].at(column)) << profile << " cycle " << k + 1 << " column " << column;
      }
      ++cycles;
      EXPECT_EQ(b[k].at("heuristic"), "new");
      repaired_or_kept += a[k].at("heuristic") == "repaired" || a[k].at("heuristic") == "kept";
    }
  }
  EXPECT_GT(repaired_or_kept, 20);
  std::filesystem::remove_all(dir);
}

TEST(SimWorld, HillsAreSeenWithTheirElevationWithinRangeAndTheRobotFeelsThem) {
  const auto sc = sim::forestScenario(5, 60.0, 0.05, 140, /*hills=*/true);
  ASSERT_TRUE(sc.world.hasElevation());
  EXPECT_EQ(sc.world.elevation(), sim::forestScenario(5, 60.0, 0.05, 140, true).world.elevation());
  const RobotModel robot = RobotModel::warthog();
  // Levelled where the robot starts and ends.
  EXPECT_LT(attitudeUse(attitudeAt(sc.world, sc.start.pose, robot), robot), 0.05);
  EXPECT_LT(attitudeUse(attitudeAt(sc.world, {sc.goal.x, sc.goal.y, 0.0}, robot), robot), 0.05);
  sim::World world(sc.world, 20.0);
  ASSERT_TRUE(world.known().hasElevation());
  const auto patch = world.observe(sc.start.pose.position());
  ASSERT_TRUE(patch.has_value());
  ASSERT_EQ(patch->elevation.size(), patch->cells.size());
  const CellIndex near = world.known().worldToCell(sc.start.pose.x + 5.0, sc.start.pose.y);
  const CellIndex far = world.known().worldToCell(sc.start.pose.x + 40.0, sc.start.pose.y);
  EXPECT_EQ(world.known().elevationAtCell(near.i, near.j), sc.world.elevationAtCell(near.i, near.j));
  EXPECT_TRUE(std::isnan(world.known().elevationAtCell(far.i, far.j))) << "beyond the sensor's range";
  EXPECT_TRUE(world.attitude(robot, sc.start.pose).known);
}

TEST(SimClosedLoop, OnASideSlopeTheRobotSlipsOffItsTrajectoryAndTheTrackerBringsItBack) {
  ServerProcess server(defaultConfig());
  ASSERT_TRUE(server.running()) << server.startError();
  client::Client client(server.address());
  // A 14-degree slope rising to the left of the way east: 14 degrees of roll all along.
  CostMap ground = emptyMap(250, 100, 0.2);
  std::vector<float> z(ground.cells().size());
  for (int j = 0; j < ground.height(); ++j)
    for (int i = 0; i < ground.width(); ++i)
      z[ground.index(i, j)] = static_cast<float>(std::tan(14.0 * M_PI / 180.0) * ground.cellCenter(i, j).y());
  ground.setElevation(std::move(z));
  const RobotModel robot = RobotModel::warthog();
  const auto drive = [&](double slip) {
    sim::World world(ground, 20.0);
    sim::RunOptions o;
    o.robot_id = "slope-" + std::to_string(slip);
    o.slip_per_metre = slip;
    o.max_cycles = 60;
    return sim::runRobot(client, world, robot, {{5.0, 10.0, 0.0}, 0.0}, {45.0, 10.0, 0.0}, o);
  };
  const sim::RunSummary slipping = drive(0.3);
  const sim::RunSummary dry = drive(0.0);
  ASSERT_TRUE(slipping.reached_goal) << slipping.outcome;
  ASSERT_TRUE(dry.reached_goal) << dry.outcome;
  EXPECT_NEAR(slipping.max_roll_deg, 14.0, 1.0);
  EXPECT_EQ(slipping.attitude, 0) << "14 degrees is within the limits";
  EXPECT_GT(slipping.max_off_track_m, dry.max_off_track_m + 0.02) << "it slips";
  EXPECT_LT(slipping.max_off_track_m, 0.5) << "and the tracker brings it back";
  double to_prev = 0.0;
  for (const auto& r : slipping.records) to_prev = std::max(to_prev, r.distance_to_prev);
  EXPECT_GT(to_prev, 0.03) << "the arbiter sees the robot off t_prev";
}

TEST(SimClosedLoop, ARobotFacingTheMapEdgeTurnsInPlaceAsPlannedOrAsALastResortWhenItCannotFollowTurns) {
  ServerProcess server(defaultConfig());
  ASSERT_TRUE(server.running()) << server.startError();
  // An empty world; the robot starts 1 m from the west edge facing it, the goal behind it: no
  // forward motion leaves that pose.
  const std::string sim = binary("tseasl-sim").string() + " --server " + server.address() +
                          " --profile default --size 40 --tree-cover 0 --start 1.2,20,3.1416 --goal 30,20,0";
  const auto dir = scratchDir("sim-recovery");
  // A Warthog that turns in place: the plan turns it, no recovery is needed.
  const auto out = run(sim + " --csv " + (dir / "cycles.csv").string());
  EXPECT_EQ(out.exit_code, 0) << out.output;
  EXPECT_NE(out.output.find("reached the goal"), std::string::npos) << out.output;
  EXPECT_NE(out.output.find(" 0 interventions"), std::string::npos) << out.output;
  EXPECT_NE(out.output.find(" 0 recoveries"), std::string::npos) << out.output;
  auto rows = readCsv(dir / "cycles.csv");
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows.front()["route"], "first_cycle") << "the first cycle has a path";
  EXPECT_GE(
      std::stoi(rows.front()["planned_turns"]) + (std::stod(rows.front()["planned_reverse_m"]) > 0 ? 1 : 0),
      1)
      << "that turns in place or backs away from the edge";
  // A robot that cannot follow turns or reverse gets forward-only plans: none leaves the pose, and
  // it recovers by itself (counted apart from planned manoeuvres).
  const auto old = run(sim + " --forward-only --csv " + (dir / "old.csv").string());
  EXPECT_EQ(old.exit_code, 0) << old.output;
  rows = readCsv(dir / "old.csv");
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows.front()["route"], "no_path") << "the first cycle finds no path";
  EXPECT_EQ(rows.front()["recovery"], "turn") << "and the robot turns in place by itself";
  for (const auto& row : rows) {
    EXPECT_EQ(row.at("planned_turns"), "0");
    EXPECT_EQ(std::stod(row.at("planned_reverse_m")), 0.0);
  }
  // Without the recovery it stays where it is until it gives up.
  const auto stuck = run(sim + " --forward-only --no-recovery --max-cycles 20");
  EXPECT_NE(stuck.exit_code, 0) << stuck.output;
  EXPECT_NE(stuck.output.find("gave up: no path"), std::string::npos) << stuck.output;
  std::filesystem::remove_all(dir);
}

TEST(SimClosedLoop, AShortStabilityExperimentWritesTableCsvAndPlotsWhoseCountsAddUp) {
  const auto dir = scratchDir("stability");
  // Seeds 14 and 15: forests both profiles get through (the forward-only lattices stall in some).
  const auto out = run(binary("tseasl_stability").string() +
                       " --profiles keasl_baseline,tseasl_0.95 --first-seed 14 --worlds 2 " +
                       "--size 100 --min-cycles 90 --out " + dir.string());
  ASSERT_EQ(out.exit_code, 0) << out.output;
  for (const char* f : {"table.md", "table.json", "cycles.csv", "mhd_all_log.png", "mhd_above_0.2.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  }
  const auto table = nlohmann::json::parse(std::ifstream(dir / "table.json"));
  std::map<std::string, int> rows;
  int tseasl_compared = 0, tseasl_disagree = 0;
  for (auto& row : readCsv(dir / "cycles.csv")) {
    ASSERT_TRUE(row.contains("prev_blocked") && row.contains("prev_collided") && row.contains("profile"));
    ++rows[row["profile"]];
    // The sim's own check of the guidance it had is the arbiter's: TSEASL reports the same.
    if (row["profile"] == "tseasl_0.95" && row["prev_blocked"] != "-1") {
      ++tseasl_compared;
      tseasl_disagree += row["prev_blocked"] != row["prev_collided"] ? 1 : 0;
    }
  }
  EXPECT_GT(tseasl_compared, 50);
  EXPECT_EQ(tseasl_disagree, 0) << "cycles whose prev_blocked is not the arbiter's prev_collided";
  ASSERT_EQ(table["profiles"].size(), 2u);
  for (const auto& p : table["profiles"]) {
    SCOPED_TRACE(p["profile"].get<std::string>());
    const int cycles = p["cycles"];
    EXPECT_GE(cycles, 90) << "about 100 cycles per profile";
    EXPECT_EQ(cycles + p["errors"].get<int>(), rows[p["profile"]]) << "the CSV has a row per cycle";
    int by_route = 0;
    for (const auto& [route, n] : p["routes"].items()) by_route += n.get<int>();
    EXPECT_EQ(by_route, cycles);
    EXPECT_LE(p["mhd_zero"].get<int>() + p["mhd_above_0_2"].get<int>(), p["mhd_defined"].get<int>());
    EXPECT_LE(p["mhd_above_1m"].get<int>(), p["mhd_above_0_2"].get<int>());
    // A cycle that publishes nothing, and the next (a first cycle again), have no MHD.
    EXPECT_GE(p["routes"].value("first_cycle", 0), p["runs"].get<int>());
    EXPECT_EQ(p["mhd_defined"].get<int>(),
              cycles - p["routes"].value("first_cycle", 0) - p["routes"].value("no_path", 0))
        << "every cycle that publishes a trajectory after another";
    EXPECT_EQ(p["reached"], 2);
    // The sim's own measures: on every cycle with an MHD, split by whether t_prev was blocked.
    EXPECT_EQ(p["side_change_defined"].get<int>(), p["mhd_defined"].get<int>());
    EXPECT_LE(p["side_changes_prev_free"].get<int>(), p["side_changes"].get<int>());
    EXPECT_EQ(p["mhd_above_0_2_prev_free"].get<int>() + p["mhd_above_0_2_prev_blocked"].get<int>(),
              p["mhd_above_0_2"].get<int>());
  }
  const auto& base = table["profiles"][0];
  const auto& tseasl = table["profiles"][1];
  EXPECT_EQ(base["routes"].value("previous_kept", 0), 0) << "the baseline always publishes t_now";
  EXPECT_GT(tseasl["mhd_zero"].get<int>(), base["mhd_zero"].get<int>())
      << "TSEASL keeps its guidance more often";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tseasl::test
