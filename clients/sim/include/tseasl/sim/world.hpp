#pragma once
// The simulated robot's world: the hidden true map, and what the robot knows of it. A 360-degree
// range sensor with occlusion reveals cells along rays from the robot; each observation reports
// the block of known cells that changed, which the robot sends as a map patch.

#include "tseasl/core/costmap.hpp"
#include "tseasl/core/evaluation.hpp"
#include "tseasl/core/map_ops.hpp"
#include "tseasl/core/robot_model.hpp"

#include <memory>
#include <optional>

namespace tseasl::sim {

class World {
 public:
  /// `truth` is hidden; the known map starts all unknown with the same geometry.
  World(CostMap truth, double sensor_range);

  [[nodiscard]] const CostMap& truth() const { return truth_; }
  [[nodiscard]] const CostMap& known() const { return known_; }
  [[nodiscard]] double sensorRange() const { return range_; }

  /// Senses from `at`: every cell within range whose ray from the robot reaches it without
  /// passing through a lethal cell becomes known (the lethal cell that stops a ray is seen too).
  /// Returns the smallest block holding every cell that changed, or nullopt when none did.
  std::optional<MapPatch> observe(const Vec2& at);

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
};

}  // namespace tseasl::sim
