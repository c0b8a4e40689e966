#pragma once
// The simulated robot's world: the hidden true map, and what the robot knows of it. A 360-degree
// range sensor with occlusion reveals cells along rays from the robot; each observation reports
// the block of known cells that changed, which the robot sends as a map patch. Optionally the
// sensor misjudges terrain: each observation of a cell that is not an obstacle reports its true
// cost plus Gaussian noise, as a terrain classifier's costs flicker from scan to scan.
//
// A world with elevation (its truth has a layer) is seen with it: the sensor reports the ground's
// elevation of every cell it reveals (NaN beyond its range, until seen), and the robot's true
// attitude is the world's (attitudeAt on the true ground).

#include "tseasl/core/costmap.hpp"
#include "tseasl/core/evaluation.hpp"
#include "tseasl/core/map_ops.hpp"
#include "tseasl/core/robot_model.hpp"
#include "tseasl/core/terrain.hpp"

#include <cstdint>
#include <memory>
#include <optional>

namespace tseasl::sim {

/// How the sensor misjudges what it sees. Obstacles (cells at or above the inscribed cost) are
/// always seen as they are; the noise is drawn anew for every cell and observation from `seed`, so
/// a run is reproducible.
struct SensorNoise {
  double terrain_sd = 0.0;  ///< cost units (0-252), standard deviation; 0: the sensor is exact
  std::uint64_t seed = 0;
};

class World {
 public:
  /// `truth` is hidden; the known map starts all unknown with the same geometry.
  World(CostMap truth, double sensor_range, SensorNoise noise = {});

  [[nodiscard]] const CostMap& truth() const { return truth_; }
  [[nodiscard]] const CostMap& known() const { return known_; }
  [[nodiscard]] double sensorRange() const { return range_; }

  /// Senses from `at`: every cell within range whose ray from the robot reaches it without
  /// passing through a lethal cell becomes known (the lethal cell that stops a ray is seen too),
  /// with the cost this observation measures (the true one when the sensor is exact).
  /// Returns the smallest block holding every cell that changed, or nullopt when none did.
  std::optional<MapPatch> observe(const Vec2& at);

  /// The robot's true attitude at `pose` (unknown on a world without elevation).
  [[nodiscard]] Attitude attitude(const RobotModel& robot, const Pose2& pose) const;

  /// True when the robot's true footprint at `pose` overlaps a true lethal cell.
  [[nodiscard]] bool collides(const RobotModel& robot, const Pose2& pose) const;
  /// Distance (m) from the footprint's outline at `pose` to the nearest true lethal cell centre
  /// (0 when it collides).
  [[nodiscard]] double clearance(const RobotModel& robot, const Pose2& pose) const;

 private:
  CostMap truth_;
  std::shared_ptr<const CostMap> truth_ptr_;
  mutable std::shared_ptr<CollisionChecker> checker_;
  CostMap known_;
  DistanceField truth_distance_;
  double range_;
  SensorNoise noise_;
  std::uint64_t observations_ = 0;
};

}  // namespace tseasl::sim
