#pragma once
// The robot as the planner models it: footprint polygon, kinematic and dynamic limits, and the
// speed it can keep on terrain of a given cell cost.

#include "tseasl/core/costmap.hpp"
#include "tseasl/core/types.hpp"

#include <array>
#include <string>
#include <vector>

namespace tseasl {

struct RobotModel {
  std::string name = "warthog";
  /// Footprint polygon in the body frame (x forward, y left), metres, convex, any winding.
  std::vector<Vec2> footprint;
  double max_speed = 2.0;           ///< m/s
  double max_accel = 1.0;           ///< m/s^2
  double max_decel = 2.0;           ///< m/s^2 (positive number)
  double max_lateral_accel = 1.0;   ///< m/s^2
  double min_turning_radius = 2.0;  ///< m
  double max_yaw_rate = 4.0;        ///< rad/s
  /// Speed at the highest traversal cost (252); the speed limit falls linearly from max_speed at
  /// cost 0 to this value. Inscribed cells (253) get this value too.
  double min_terrain_speed = 0.25;  ///< m/s

  /// A Clearpath Warthog planned with conservative off-road limits.
  static RobotModel warthog();

  /// Empty string if the model is usable, otherwise what is wrong with it (names the field).
  [[nodiscard]] std::string validate() const;

  /// Radius of the largest circle about the origin inside the footprint.
  [[nodiscard]] double inscribedRadius() const;
  /// Radius of the smallest circle about the origin containing the footprint.
  [[nodiscard]] double circumscribedRadius() const;
  [[nodiscard]] double maxCurvature() const { return 1.0 / min_turning_radius; }

  /// Speed limit (m/s) on a cell of the given cost: 0 for lethal, the policy decides unknown.
  [[nodiscard]] double terrainSpeed(std::uint8_t cell, const UnknownCellPolicy& policy) const;
  /// Terrain speed for every cell value, as a lookup table.
  [[nodiscard]] std::array<double, 256> terrainSpeedTable(const UnknownCellPolicy& policy) const;
  /// Highest speed allowed at curvature kappa by max_speed and the lateral acceleration limit.
  [[nodiscard]] double curvatureSpeedCap(double kappa) const;
};

/// Cells covered by the footprint at pose (x, y, yaw), relative to the cell whose centre is the
/// origin (0, 0) of the given coordinates: a cell is covered when its centre is inside the
/// polygon or the polygon's outline passes through it (as costmap_2d rasterises footprints).
[[nodiscard]] std::vector<CellIndex> footprintCells(const std::vector<Vec2>& footprint, const Pose2& pose,
                                                    double resolution);

/// True when point p is inside (or on) the convex polygon.
[[nodiscard]] bool pointInPolygon(const std::vector<Vec2>& polygon, const Vec2& p);

}  // namespace tseasl
