// The ground's shape: elevation sampling, the attitude on the wheel contact points, the limits it
// sets, the slope cost of a 2D planner, and the elevation tiles of ../shared/data/terrain.
#include "tseasl/core/terrain.hpp"
#include "test_support.hpp"
#include "tseasl/core/error.hpp"
#include "tseasl/core/evaluation.hpp"
#include "tseasl/core/map_ops.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>

namespace tseasl {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// A map of w x h cells whose elevation is the plane z = z0 + gx x + gy y at the cell centres.
CostMap planeMap(int w, int h, double r, double gx, double gy, double z0 = 10.0) {
  CostMap map = test::emptyMap(w, h, r);
  std::vector<float> z(map.cells().size());
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const Vec2 c = map.cellCenter(i, j);
      z[map.index(i, j)] = static_cast<float>(z0 + gx * c.x() + gy * c.y());
    }
  }
  map.setElevation(std::move(z));
  return map;
}

TEST(Terrain, ElevationIsBilinearBetweenCellCentresAndUnknownOffTheMap) {
  const CostMap map = planeMap(50, 40, 0.2, 0.3, -0.1);
  EXPECT_NEAR(elevationAt(map, 3.33, 2.71), 10.0 + 0.3 * 3.33 - 0.1 * 2.71, 1e-4);
  EXPECT_TRUE(std::isnan(elevationAt(map, -0.1, 2.0)));
  EXPECT_TRUE(std::isnan(elevationAt(map, 5.0, 8.01)));
  EXPECT_TRUE(std::isnan(elevationAt(test::emptyMap(10, 10, 0.2), 1.0, 1.0))) << "no elevation layer";
  CostMap holes = map;
  holes.mutableElevation()[holes.index(10, 10)] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(std::isnan(elevationAt(holes, 2.05, 2.05))) << "an unknown neighbour makes it unknown";
}

TEST(Terrain, AttitudeFromTheContactPlaneFollowsRep103) {
  const RobotModel robot = RobotModel::warthog();
  const Attitude flat = attitudeFromContacts(1, 1, 1, 1, robot);
  EXPECT_TRUE(flat.known);
  EXPECT_EQ(flat.roll, 0.0);
  EXPECT_EQ(flat.pitch, 0.0);
  // Ground rising 20 degrees ahead: the nose is up, a negative pitch.
  const double rise = std::tan(20 * kDeg) * robot.terrain.wheelbase;
  const Attitude up = attitudeFromContacts(rise, rise, 0, 0, robot);
  EXPECT_NEAR(up.pitch, -20 * kDeg, 1e-9);
  EXPECT_NEAR(up.roll, 0.0, 1e-12);
  // The left side 15 degrees higher: a positive roll.
  const double side = std::tan(15 * kDeg) * robot.terrain.track;
  const Attitude left = attitudeFromContacts(side, 0, side, 0, robot);
  EXPECT_NEAR(left.roll, 15 * kDeg, 1e-9);
  EXPECT_NEAR(left.pitch, 0.0, 1e-12);
  EXPECT_FALSE(attitudeFromContacts(std::nan(""), 0, 0, 0, robot).known);
}

TEST(Terrain, OneSlopeIsPitchHeadingUpItAndRollAcrossIt) {
  // The ground rises 0.3 (16.7 degrees) towards +x: climbing it straight is pitch, crossing it
  // roll, which is what a 2D cost map cannot tell apart.
  const RobotModel robot = RobotModel::warthog();
  const CostMap map = planeMap(100, 100, 0.2, 0.3, 0.0);
  const double angle = std::atan(0.3);
  const Attitude climbing = attitudeAt(map, {10, 10, 0.0}, robot);
  EXPECT_NEAR(climbing.pitch, -angle, 1e-4);
  EXPECT_NEAR(climbing.roll, 0.0, 1e-4);
  const Attitude crossing = attitudeAt(map, {10, 10, std::numbers::pi / 2}, robot);  // facing +y: +x is right
  EXPECT_NEAR(crossing.pitch, 0.0, 1e-4);
  EXPECT_NEAR(crossing.roll, -angle, 1e-4) << "the right side is higher";
  const Attitude diagonal = attitudeAt(map, {10, 10, std::numbers::pi / 4}, robot);
  EXPECT_LT(std::abs(diagonal.pitch), angle);
  EXPECT_LT(std::abs(diagonal.roll), angle);
  EXPECT_FALSE(attitudeAt(map, {0.1, 10, 0.0}, robot).known) << "a wheel off the map";
}

TEST(Terrain, SpeedFallsWithTheAttitudeAndStopsBeyondTheLimits) {
  RobotModel robot = RobotModel::warthog();
  const auto at = [&](double roll, double pitch) { return attitudeSpeedCap({roll, pitch, true}, robot); };
  const double max_roll = robot.terrain.max_roll;
  const double max_pitch = robot.terrain.max_pitch;
  const double knee = robot.terrain.speed_knee;
  EXPECT_EQ(at(0, 0), robot.max_speed);
  // The use is sin(roll) / sin(max_roll) in roll and tan(pitch) / tan(max_pitch) in pitch.
  EXPECT_EQ(at(std::asin(knee * std::sin(max_roll)) * 0.999, 0), robot.max_speed);
  EXPECT_LT(at(knee * max_roll * 1.05, 0), robot.max_speed);
  EXPECT_NEAR(at(max_roll, 0), robot.terrain.min_speed, 1e-9);
  EXPECT_NEAR(at(0, -max_pitch), robot.terrain.min_speed, 1e-9);
  const double mid = 0.5 * (1.0 + knee);
  EXPECT_NEAR(at(0, std::atan(mid * std::tan(max_pitch))), 0.5 * (robot.max_speed + robot.terrain.min_speed),
              1e-9);
  EXPECT_EQ(at(max_roll * 1.01, 0), 0.0);
  EXPECT_EQ(at(0, -max_pitch * 1.01), 0.0);
  // The planner's form from the contact plane agrees.
  const AttitudeLimits limits(robot);
  const double b = 0.2, c = -0.15;
  const Attitude from_plane{std::asin(c / std::sqrt(1 + b * b + c * c)), -std::atan(b), true};
  EXPECT_NEAR(attitudeUseOfPlane(b, c, limits), attitudeUse(from_plane, robot), 1e-12);
  EXPECT_EQ(attitudeSpeedCap({}, robot), robot.max_speed) << "unknown ground is not limited";
}

TEST(Terrain, GravityAlongTheSlopeTakesFromAccelerationUphillAndFromBrakingDownhill) {
  RobotModel robot = RobotModel::warthog();
  const SlopeLimits flat = slopeLimits(0.0, robot);
  EXPECT_EQ(flat.accel, robot.max_accel);
  EXPECT_EQ(flat.decel, robot.max_decel);
  const SlopeLimits up = slopeLimits(28 * kDeg, robot);
  EXPECT_LT(up.accel, robot.max_accel);
  EXPECT_NEAR(up.accel, 9.80665 * (robot.terrain.traction * std::cos(28 * kDeg) - std::sin(28 * kDeg)), 1e-9);
  EXPECT_EQ(up.decel, robot.max_decel) << "uphill gravity helps braking";
  const SlopeLimits down = slopeLimits(-28 * kDeg, robot);
  EXPECT_EQ(down.accel, robot.max_accel);
  EXPECT_NEAR(down.decel, 9.80665 * (robot.terrain.traction * std::cos(28 * kDeg) - std::sin(28 * kDeg)),
              1e-9);
  EXPECT_GE(slopeLimits(60 * kDeg, robot).accel, 0.1 * robot.max_accel) << "never below the floor";
}

TEST(Terrain, TheSlopeCostOfA2DPlannerIsTheSteepestSlopeUnderTheFootprint) {
  const RobotModel robot = RobotModel::warthog();
  // Flat on the left half, a 30-degree slope on the right half.
  CostMap map = test::emptyMap(100, 50, 0.2);
  std::vector<float> z(map.cells().size());
  for (int j = 0; j < 50; ++j) {
    for (int i = 0; i < 100; ++i) {
      const double x = map.cellCenter(i, j).x();
      z[map.index(i, j)] = static_cast<float>(x < 10.0 ? 0.0 : (x - 10.0) * std::tan(30 * kDeg));
    }
  }
  map.setElevation(z);
  const auto slopes = slopeAngles(map);
  EXPECT_NEAR(slopes[map.index(80, 25)], 30 * kDeg, 1e-4);
  EXPECT_NEAR(slopes[map.index(20, 25)], 0.0, 1e-6);
  const CostMap costed = withSlopeCost(map, robot, 5 * kDeg, 20 * kDeg);
  EXPECT_EQ(costed.at(80, 25), cost::kLethal) << "30 degrees is beyond the lethal slope";
  EXPECT_EQ(costed.at(10, 25), cost::kFree) << "flat ground far from the slope";
  // The slope the wheels feel, over about half a metre each way: just past the kink most of it,
  // a metre before it none.
  EXPECT_EQ(costed.at(51, 25), cost::kLethal) << "x = 10.3 m";
  EXPECT_EQ(costed.at(45, 25), cost::kFree) << "x = 9.1 m";
  // A 12.5-degree slope costs half way.
  CostMap gentle = planeMap(60, 60, 0.2, std::tan(12.5 * kDeg), 0.0);
  const CostMap g = withSlopeCost(gentle, robot, 5 * kDeg, 20 * kDeg);
  EXPECT_NEAR(g.at(30, 30), 126, 2);
  EXPECT_EQ(withSlopeCost(test::emptyMap(20, 20, 0.2), robot, 0.1, 0.3).cells(),
            test::emptyMap(20, 20, 0.2).cells());
}

TEST(Terrain, ReadsTheLidarTilesOfTheSharedData) {
  const ElevationGrid slovenia = loadElevation(test::sharedData("terrain/slovenia_hills.yaml"));
  EXPECT_EQ(slovenia.info.width, 1000);
  EXPECT_EQ(slovenia.info.height, 1000);
  EXPECT_DOUBLE_EQ(slovenia.info.resolution, 0.2);
  const auto [lo, hi] = std::minmax_element(slovenia.z.begin(), slovenia.z.end());
  // SOURCES.md: 259.98 to 307.75 m, stored between 259.9 and 307.8.
  EXPECT_NEAR(*lo, 259.98, 0.02);
  EXPECT_NEAR(*hi, 307.75, 0.02);
  const ElevationGrid moraine = loadElevation(test::sharedData("terrain/minnesota_moraine.yaml"));
  const auto [mlo, mhi] = std::minmax_element(moraine.z.begin(), moraine.z.end());
  EXPECT_NEAR(*mlo, 379.76, 0.02);
  EXPECT_NEAR(*mhi, 402.04, 0.02);
  // Slopes as SOURCES.md gives them: a median of 12.4 degrees on the Slovenian tile.
  CostMap map = test::emptyMap(1000, 1000, 0.2);
  setElevationFrom(map, slovenia);
  auto slopes = slopeAngles(map);
  std::nth_element(slopes.begin(), slopes.begin() + static_cast<long>(slopes.size() / 2), slopes.end());
  EXPECT_NEAR(slopes[slopes.size() / 2] / kDeg, 12.4, 0.3);
}

TEST(Terrain, ElevationFilesRoundTripAndResampleOntoAnotherGrid) {
  ElevationGrid g;
  g.info.resolution = 1.0;
  g.info.width = 30;
  g.info.height = 20;
  for (int j = 0; j < 20; ++j)
    for (int i = 0; i < 30; ++i) g.z.push_back(static_cast<float>(100.0 + 0.5 * (i + 0.5) - 0.2 * (j + 0.5)));
  const auto dir = std::filesystem::temp_directory_path() / ("tseasl_terrain_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  saveElevation(g, dir / "plane.yaml");
  const ElevationGrid back = loadElevation(dir / "plane.yaml");
  ASSERT_EQ(back.z.size(), g.z.size());
  for (std::size_t k = 0; k < g.z.size(); ++k) EXPECT_NEAR(back.z[k], g.z[k], 0.001);
  // Onto a 0.2 m map: bilinear, so a plane stays a plane between the 1 m centres.
  CostMap map = test::emptyMap(150, 100, 0.2);
  setElevationFrom(map, back);
  EXPECT_NEAR(map.elevationAtCell(50, 40), 100.0 + 0.5 * 10.1 - 0.2 * 8.1, 0.002);
  EXPECT_TRUE(std::isnan(map.elevationAtCell(149, 99)) == false);
  std::filesystem::remove_all(dir);
  EXPECT_THROW((void)loadElevation(dir / "missing.yaml"), Error);
}

TEST(Terrain, TheElevationLayerTravelsWithPatchesAndResampling) {
  CostMap map = test::emptyMap(20, 10, 0.2);
  EXPECT_FALSE(map.hasElevation());
  EXPECT_TRUE(std::isnan(map.elevationAtCell(3, 3)));
  EXPECT_THROW(map.setElevation(std::vector<float>(199, 0.0F)), Error);
  // A patch with elevation onto a map without: the rest of the layer is unknown.
  MapPatch patch{2, 3, 4, 2, std::vector<std::uint8_t>(8, 7), std::vector<float>(8, 5.5F)};
  map.applyPatch(patch);
  ASSERT_TRUE(map.hasElevation());
  EXPECT_EQ(map.elevationAtCell(5, 4), 5.5F);
  EXPECT_TRUE(std::isnan(map.elevationAtCell(6, 4)));
  EXPECT_EQ(map.at(5, 4), 7);
  const MapPatch back = map.extractPatch(2, 3, 4, 2);
  EXPECT_EQ(back.elevation, patch.elevation);
  // A patch without elevation leaves the layer alone; a wrong count is refused.
  map.applyPatch(MapPatch{2, 3, 1, 1, {9}});
  EXPECT_EQ(map.elevationAtCell(2, 3), 5.5F);
  patch.elevation.pop_back();
  EXPECT_THROW(map.applyPatch(patch), Error);
  // Resampling keeps the ground: a plane stays the plane at the new cell centres.
  const CostMap plane = planeMap(40, 40, 0.1, 0.5, 0.25, 3.0);
  const CostMap coarse = resampleConservative(plane, 0.2);
  ASSERT_TRUE(coarse.hasElevation());
  const Vec2 c = coarse.cellCenter(7, 9);
  EXPECT_NEAR(coarse.elevationAtCell(7, 9), 3.0 + 0.5 * c.x() + 0.25 * c.y(), 1e-4);
  map.setElevation({});
  EXPECT_FALSE(map.hasElevation());
}

TEST(Terrain, TheEvaluationReportsTheAttitudeAndATerrainAwareCheckerHoldsThePathToIt) {
  const RobotModel robot = RobotModel::warthog();
  // 22 degrees rising towards +y: along x that is 22 degrees of roll (limit 20), along y of pitch.
  const auto map = std::make_shared<const CostMap>(planeMap(200, 200, 0.2, 0.0, std::tan(22 * kDeg)));
  std::vector<Pose2> across, up;
  for (int k = 0; k <= 100; ++k) {
    across.push_back({10.0 + 0.1 * k, 20.0, 0.0});
    up.push_back({20.0, 10.0 + 0.1 * k, std::numbers::pi / 2});
  }
  const CollisionChecker flat_checker(map, robot, UnknownCellPolicy{});
  const CollisionChecker ground_checker(map, robot, UnknownCellPolicy{}, true);
  EXPECT_FALSE(flat_checker.terrainAware());
  EXPECT_TRUE(ground_checker.terrainAware());
  const PathEvaluation reported = evaluatePath(Trajectory::fromPoses(across), 0.0, flat_checker);
  EXPECT_FALSE(reported.attitude_ok);
  EXPECT_FALSE(reported.attitude_limited);
  EXPECT_TRUE(reported.feasible()) << "a 2D checker only reports it";
  EXPECT_NEAR(reported.max_abs_roll, 22 * kDeg, 1e-3);
  EXPECT_NEAR(reported.trajectory.points[50].roll, 22 * kDeg, 1e-3) << "the left side is higher";
  const PathEvaluation held = evaluatePath(Trajectory::fromPoses(across), 0.0, ground_checker);
  EXPECT_FALSE(held.feasible());
  EXPECT_EQ(held.first_attitude_violation, 0);
  EXPECT_TRUE(ground_checker.attitudeBlocked(across.front()));
  // Straight up it is within the limits and slower than on the flat; with less traction the
  // slope takes from the acceleration uphill and from the braking downhill.
  const PathEvaluation climb = evaluatePath(Trajectory::fromPoses(up), 0.0, ground_checker);
  EXPECT_TRUE(climb.feasible());
  EXPECT_NEAR(climb.max_abs_pitch, 22 * kDeg, 1e-3);
  const PathEvaluation level = evaluatePath(Trajectory::fromPoses(up), 0.0, flat_checker);
  EXPECT_GT(climb.duration, level.duration * 1.1);
  for (const auto& p : climb.trajectory.points) {
    EXPECT_LE(p.v, attitudeSpeedCap({p.roll, p.pitch, true}, robot) + 1e-9);
  }
  RobotModel grippy = robot;
  grippy.terrain.traction = 0.45;  // braking downhill at 22 degrees: 9.81 (0.45 cos 22 - sin 22) = 0.42 m/s^2
  const auto down_map = std::make_shared<const CostMap>(planeMap(200, 200, 0.2, 0.0, -std::tan(22 * kDeg)));
  const PathEvaluation down = evaluatePath(Trajectory::fromPoses(up), 0.0,
                                           CollisionChecker(down_map, grippy, UnknownCellPolicy{}, true));
  const PathEvaluation upwards =
      evaluatePath(Trajectory::fromPoses(up), 0.0, CollisionChecker(map, grippy, UnknownCellPolicy{}, true));
  const PathEvaluation down_full = evaluatePath(Trajectory::fromPoses(up), 0.0,
                                                CollisionChecker(down_map, robot, UnknownCellPolicy{}, true));
  EXPECT_GT(upwards.duration, climb.duration + 0.5) << "speeding up uphill takes longer";
  EXPECT_GT(down.duration, down_full.duration + 0.5) << "the stop at the end starts further back";
}

TEST(Terrain, APathFromBeyondTheAttitudeLimitsMayLeaveThemButNotGoDeeperOrComeBack) {
  const RobotModel robot = RobotModel::warthog();
  // The slope across x grows with y, 4 degrees per metre from y = 10 m: driving along x, the roll
  // reaches the 20-degree limit near y = 15 m, 22 degrees at 15.5 m.
  CostMap m = test::emptyMap(200, 200, 0.2);
  std::vector<float> z(m.cells().size());
  // The elevation is the integral of the slope along y (the slope grows linearly with y).
  for (int j = 0; j < m.height(); ++j) {
    const double y = m.cellCenter(0, j).y();
    const double t = std::max(0.0, y - 10.0);
    // d z / d y = tan(k t) ~ k t + (k t)^3 / 3 with k = 4 deg / m: integrated.
    const double k = 4.0 * kDeg;
    const double rise = k * t * t / 2.0 + k * k * k * t * t * t * t / 12.0;
    for (int i = 0; i < m.width(); ++i) z[m.index(i, j)] = static_cast<float>(10.0 + rise);
  }
  m.setElevation(std::move(z));
  const auto map = std::make_shared<const CostMap>(std::move(m));
  const CollisionChecker checker(map, robot, UnknownCellPolicy{}, true);
  // Driving along x, sliding the path downhill (towards lower y) as it goes: it starts beyond the
  // roll limit and gets back within it.
  std::vector<Pose2> out_of_it;
  for (int k = 0; k <= 60; ++k) out_of_it.push_back({20.0 + 0.1 * k, 15.5 - 0.05 * k, 0.0});
  ASSERT_GT(checker.attitudeUseAt(out_of_it.front()), 1.02);
  const PathEvaluation leaves = evaluatePath(Trajectory::fromPoses(out_of_it), 0.0, checker);
  EXPECT_TRUE(leaves.attitude_ok);
  EXPECT_TRUE(leaves.feasible());
  EXPECT_TRUE(std::isfinite(leaves.duration)) << "the leading points drive at the limits' speed";
  // Deeper first: blocked where it goes beyond the start's use.
  std::vector<Pose2> deeper;
  for (int k = 0; k <= 60; ++k) deeper.push_back({20.0 + 0.1 * k, 15.5 + 0.05 * k, 0.0});
  const PathEvaluation worse = evaluatePath(Trajectory::fromPoses(deeper), 0.0, checker);
  EXPECT_FALSE(worse.attitude_ok);
  EXPECT_GT(worse.first_attitude_violation, 0);
  // Out and back in: the limits hold once it was within them.
  std::vector<Pose2> back;
  for (int k = 0; k <= 60; ++k) back.push_back({20.0 + 0.1 * k, 15.5 - 0.05 * k, 0.0});
  for (int k = 1; k <= 60; ++k) back.push_back({26.0 + 0.1 * k, 12.5 + 0.05 * k, 0.0});
  const PathEvaluation returns = evaluatePath(Trajectory::fromPoses(back), 0.0, checker);
  EXPECT_FALSE(returns.attitude_ok);
  EXPECT_GT(returns.first_attitude_violation, 60);
  // Never back within them: not a way out.
  std::vector<Pose2> along;
  for (int k = 0; k <= 60; ++k) along.push_back({20.0 + 0.1 * k, 15.5, 0.0});
  const PathEvaluation level = evaluatePath(Trajectory::fromPoses(along), 0.0, checker);
  EXPECT_FALSE(level.attitude_ok);
  EXPECT_EQ(level.first_attitude_violation, 0);
  // From within the limits nothing changes: a point beyond them is a violation.
  std::vector<Pose2> into;
  for (int k = 0; k <= 60; ++k) into.push_back({20.0 + 0.1 * k, 12.5 + 0.05 * k, 0.0});
  const PathEvaluation enters = evaluatePath(Trajectory::fromPoses(into), 0.0, checker);
  EXPECT_FALSE(enters.attitude_ok);
  EXPECT_GT(enters.first_attitude_violation, 0);
}

TEST(Terrain, GeneratedGroundIsSeededWithMostSlopesDrivable) {
  GridInfo grid;
  grid.resolution = 0.2;
  grid.width = 500;
  grid.height = 500;
  TerrainOptions o;
  o.seed = 7;
  const ElevationGrid a = generateTerrain(grid, o);
  EXPECT_EQ(a.z, generateTerrain(grid, o).z) << "the same seed, the same ground";
  o.seed = 8;
  EXPECT_NE(a.z, generateTerrain(grid, o).z);
  CostMap map(grid);
  map.setElevation(a.z);
  auto slopes = slopeAngles(map, 0.5);
  std::sort(slopes.begin(), slopes.end());
  const double median = slopes[slopes.size() / 2] / kDeg;
  const double p90 = slopes[slopes.size() * 9 / 10] / kDeg;
  EXPECT_GT(median, 3.0) << "hills, not a plain";
  EXPECT_LT(p90, 25.0) << "most of it is drivable";
  EXPECT_GT(p90, 12.0) << "some of it is steep (median " << median << ")";
  const auto [lo, hi] = std::minmax_element(a.z.begin(), a.z.end());
  EXPECT_GT(*hi - *lo, 3.0);
}

}  // namespace
}  // namespace tseasl
