#pragma once
// The robot as the planner models it: footprint polygon, kinematic and dynamic limits, and the
// speed it can keep on terrain of a given cell cost.

#include "tseasl/core/costmap.hpp"
#include "tseasl/core/types.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace tseasl {

struct RobotModel {
  std::string name = "warthog";
  /// Footprint polygon in the body frame (x forward, y left), metres, convex, any winding: the
  /// polygon every collision check uses, padding included (see footprint_padding).
  std::vector<Vec2> footprint;
  /// Metres by which `footprint` exceeds the robot's body on every side: a margin for tracking
  /// error (Nav2's footprint_padding). A robot inside its margin may still start, and a path from
  /// there only has to leave the margin without touching with the body (see MarginExit).
  double footprint_padding = 0.0;
  double max_speed = 2.0;           ///< m/s
  double max_accel = 1.0;           ///< m/s^2
  double max_decel = 2.0;           ///< m/s^2 (positive number)
  double max_lateral_accel = 1.0;   ///< m/s^2
  double min_turning_radius = 2.0;  ///< m
  double max_yaw_rate = 4.0;        ///< rad/s
  /// Speed at the highest traversal cost (252); the speed limit falls linearly from max_speed at
  /// cost 0 to this value. Inscribed cells (253) get this value too.
  double min_terrain_speed = 0.25;  ///< m/s

  // Skid-steer motions. Every change of direction (forward to reverse and back, into and out of a
  // turn in place) stops the robot.
  /// Whether the robot may turn in place (about its origin), from rest to rest under max_yaw_rate
  /// and max_yaw_accel.
  bool turn_in_place = true;
  double max_yaw_accel = 1.0;  ///< rad/s^2, for turns in place
  struct Reverse {
    bool enabled = true;       ///< whether the robot may drive backwards
    double max_speed = 1.0;    ///< m/s, at most max_speed
    double cost_factor = 2.0;  ///< reverse time counts this many times in the cost; >= 1
  } reverse;

  // The ground's shape, for terrain-aware planning on maps with elevation (see terrain.hpp).
  // Defaults: a Clearpath Warthog (its datasheet: 1.52 m x 1.38 m body, wheels 0.915 m apart
  // along and 1.165 m across). With the centre of gravity about 0.52 m above the ground its
  // static tip-over angles are atan(0.58 / 0.52) = 48 degrees in roll and atan(0.46 / 0.52) = 41
  // in pitch; the limits keep well inside them (20 and 25 degrees), for dynamics, loose ground
  // and the error of a plane through four contact points.
  struct Terrain {
    double wheelbase = 0.915;              ///< m, front to rear contact points
    double track = 1.165;                  ///< m, left to right contact points
    double max_roll = fromDegrees(20.0);   ///< rad
    double max_pitch = fromDegrees(25.0);  ///< rad
    /// Friction coefficient of the wheels on the ground: what acceleration and braking the slope
    /// leaves (0.6, loose soil and grass).
    double traction = 0.6;
    /// The attitude speed limit: max_speed until the robot uses this fraction of its attitude
    /// limits, then falling linearly to `min_speed` at the limits (see attitudeSpeedCap).
    double speed_knee = 0.5;
    double min_speed = 0.5;  ///< m/s
  } terrain;

  /// A Clearpath Warthog planned with conservative off-road limits.
  static RobotModel warthog();

  /// Empty string if the model is usable, otherwise what is wrong with it (names the field).
  [[nodiscard]] std::string validate() const;

  /// Radius of the largest circle about the origin inside the footprint.
  [[nodiscard]] double inscribedRadius() const;
  /// Radius of the smallest circle about the origin containing the footprint.
  [[nodiscard]] double circumscribedRadius() const;
  [[nodiscard]] double maxCurvature() const { return 1.0 / min_turning_radius; }
  /// The body: `footprint` without its padding.
  [[nodiscard]] std::vector<Vec2> bodyFootprint() const;
  /// Grows the footprint by `padding` metres on every side and records it in footprint_padding.
  void padFootprint(double padding);

  /// Speed limit (m/s) on a cell of the given cost: 0 for lethal, the policy decides unknown.
  [[nodiscard]] double terrainSpeed(std::uint8_t cell, const UnknownCellPolicy& policy) const;
  /// Terrain speed for every cell value, as a lookup table.
  [[nodiscard]] std::array<double, 256> terrainSpeedTable(const UnknownCellPolicy& policy) const;
  /// Highest speed allowed at curvature kappa by max_speed and the lateral acceleration limit.
  [[nodiscard]] double curvatureSpeedCap(double kappa) const;
  /// The same for driving backwards: also at most reverse.max_speed.
  [[nodiscard]] double reverseSpeedCap(double kappa) const {
    return std::min(reverse.max_speed, curvatureSpeedCap(kappa));
  }
  /// Duration (s) of a turn in place by |angle| rad from rest to rest: max_yaw_accel up to
  /// max_yaw_rate, then down again (a triangle when the rate is not reached).
  [[nodiscard]] double turnInPlaceDuration(double angle) const;
  /// Time (s) and yaw rate (rad/s, >= 0) at `turned` rad into such a turn of `total` rad.
  struct TurnSample {
    double t;
    double omega;
  };
  [[nodiscard]] TurnSample turnInPlaceAt(double total, double turned) const;
  /// The attitude limits in the form the checks compare them.
  [[nodiscard]] double sinMaxRoll() const { return std::sin(terrain.max_roll); }
  [[nodiscard]] double tanMaxPitch() const { return std::tan(terrain.max_pitch); }
  /// The same robot without turns in place or reverse: the forward-only planner.
  [[nodiscard]] RobotModel forwardOnly() const {
    RobotModel m = *this;
    m.turn_in_place = false;
    m.reverse.enabled = false;
    return m;
  }
};

/// Cells covered by the footprint at pose (x, y, yaw), relative to the cell whose centre is the
/// origin (0, 0) of the given coordinates: a cell is covered when its centre is inside the
/// polygon or the polygon's outline passes through it (as costmap_2d rasterises footprints).
[[nodiscard]] std::vector<CellIndex> footprintCells(const std::vector<Vec2>& footprint, const Pose2& pose,
                                                    double resolution);

/// The convex polygon with every edge moved `distance` metres outwards (inwards when negative).
[[nodiscard]] std::vector<Vec2> offsetConvexPolygon(const std::vector<Vec2>& polygon, double distance);

/// True when point p is inside (or on) the convex polygon.
[[nodiscard]] bool pointInPolygon(const std::vector<Vec2>& polygon, const Vec2& p);

template <class Visit>
bool visitFootprintCells(const std::vector<Vec2>& footprint, const Pose2& pose, double resolution,
                         Visit&& visit) {
  constexpr std::size_t kMaxPoints = 16;
  if (footprint.size() < 3 || footprint.size() > kMaxPoints) return false;
  const double c = std::cos(pose.yaw);
  const double s = std::sin(pose.yaw);
  std::array<Vec2, kMaxPoints> world;
  double min_y = 1e300;
  double max_y = -1e300;
  for (std::size_t k = 0; k < footprint.size(); ++k) {
    const Vec2& p = footprint[k];
    world[k] = {pose.x + c * p.x() - s * p.y(), pose.y + s * p.x() + c * p.y()};
    min_y = std::min(min_y, world[k].y());
    max_y = std::max(max_y, world[k].y());
  }
  const std::size_t n = footprint.size();
  auto toCell = [resolution](double v) { return static_cast<int>(std::floor(v / resolution + 0.5)); };
  // Interior: cells whose centre is inside, row by row (a convex polygon cuts each row of cell
  // centres in one interval).
  for (int j = toCell(min_y); j <= toCell(max_y); ++j) {
    const double y = j * resolution;
    double lo = 1e300;
    double hi = -1e300;
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2 a = world[k];
      const Vec2 b = world[(k + 1) % n];
      if ((a.y() - y) * (b.y() - y) > 0.0 || a.y() == b.y()) continue;
      const double x = a.x() + (y - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    if (lo > hi) continue;
    const int ilo = static_cast<int>(std::ceil(lo / resolution - 1e-9));
    const int ihi = static_cast<int>(std::floor(hi / resolution + 1e-9));
    for (int i = ilo; i <= ihi; ++i) {
      if (visit(i, j)) return true;
    }
  }
  // The outline, sampled finer than a cell, so thin footprints and edges are never missed
  // (consecutive samples in one cell visit it once).
  int last_i = 0;
  int last_j = 0;
  bool have_last = false;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 a = world[k];
    const Vec2 b = world[(k + 1) % n];
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (resolution * 0.25))));
    for (int t = 0; t <= steps; ++t) {
      const Vec2 p = a + (b - a) * (static_cast<double>(t) / steps);
      const int i = toCell(p.x());
      const int j = toCell(p.y());
      if (have_last && i == last_i && j == last_j) continue;
      have_last = true;
      last_i = i;
      last_j = j;
      if (visit(i, j)) return true;
    }
  }
  return false;
}

}  // namespace tseasl
