#pragma once
// The ground's shape under the robot, from a cost map's elevation layer: the attitude (roll and
// pitch) on the wheel contact points, the speed limit it sets, the acceleration and braking the
// slope leaves, a heading-independent slope cost for a 2D planner, and elevation files.
//
// Angles follow ROS REP 103 in the body frame (x forward, y left, z up): roll about x, positive
// when the left side is higher; pitch about y, positive when the nose is LOWER (so climbing a hill
// ahead is a negative pitch).

#include "tseasl/core/costmap.hpp"
#include "tseasl/core/robot_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <vector>

namespace tseasl {

/// The robot's attitude at a pose: the least-squares plane through its four wheel contact points
/// (x = +-wheelbase/2, y = +-track/2) on the elevation, its tilt in the body frame. What this
/// leaves out: suspension travel, tyre deflection, the chassis touching the ground between the
/// wheels (high-centring), and dynamics (the attitude is static).
struct Attitude {
  double roll = 0.0;   ///< rad, positive when the left side is higher
  double pitch = 0.0;  ///< rad, positive when the nose is lower
  /// False when a contact point's elevation is unknown (NaN, or off the map): roll and pitch are 0
  /// then, and no attitude limit applies (as unknown cells are planned through at a cost).
  bool known = false;
};

/// The elevation (m) at a world point: bilinear between the centres of the cells around it; NaN
/// where one of them is unknown or the point is off the map (or the map has no elevation).
[[nodiscard]] double elevationAt(const CostMap& map, double x, double y);

/// The attitude from the four contact elevations: front-left, front-right, rear-left, rear-right.
[[nodiscard]] Attitude attitudeFromContacts(double z_fl, double z_fr, double z_rl, double z_rr,
                                            const RobotModel& robot);
/// The attitude at `pose` on `map`'s elevation (unknown when the map has none).
[[nodiscard]] Attitude attitudeAt(const CostMap& map, const Pose2& pose, const RobotModel& robot);
/// The wheel contact points' body-frame positions: front-left, front-right, rear-left, rear-right.
[[nodiscard]] std::array<Vec2, 4> contactPoints(const RobotModel& robot);

/// How much of its attitude limits the robot uses: max(|sin roll| / sin max_roll, |tan pitch| /
/// tan max_pitch), 0 when unknown. Above 1 the pose is infeasible. (Sine and tangent because the
/// contact plane gives them without trigonometry; the use is monotone in each angle, so the limits
/// are exactly the angles.)
[[nodiscard]] double attitudeUse(const Attitude& attitude, const RobotModel& robot);
/// The limits in the form the planner's inner loop compares them.
struct AttitudeLimits {
  double sin_max_roll;
  double tan_max_pitch;
  explicit AttitudeLimits(const RobotModel& robot);
};
/// attitudeUse from the contact plane z = z0 + b x + c y in the body frame (b = -tan pitch, c /
/// sqrt(1 + b^2 + c^2) = sin roll).
[[nodiscard]] inline double attitudeUseOfPlane(double b, double c, const AttitudeLimits& limits) {
  const double k = std::sqrt(1.0 + b * b + c * c);
  return std::max(std::abs(c) / (k * limits.sin_max_roll), std::abs(b) / limits.tan_max_pitch);
}
/// The speed (m/s) an attitude use allows: max_speed while it is at most terrain.speed_knee, then
/// falling linearly to terrain.min_speed at 1 (the limits); 0 beyond. (Inline: KEASL's inner loop
/// calls it per pose sample.)
[[nodiscard]] inline double speedCapForAttitudeUse(double use, const RobotModel& robot) {
  if (use > 1.0) return 0.0;
  if (use <= robot.terrain.speed_knee) return robot.max_speed;
  const double f = (use - robot.terrain.speed_knee) / (1.0 - robot.terrain.speed_knee);
  return robot.max_speed + f * (std::min(robot.terrain.min_speed, robot.max_speed) - robot.max_speed);
}
/// speedCapForAttitudeUse(attitudeUse(attitude)).
[[nodiscard]] double attitudeSpeedCap(const Attitude& attitude, const RobotModel& robot);

/// The acceleration and braking (m/s^2) the ground leaves along the way of travel: with grade g
/// = the angle the robot climbs (negative downhill) and traction mu, at most
/// min(max_accel, 9.81 (mu cos g - sin g)) and min(max_decel, 9.81 (mu cos g + sin g)), and at
/// least a tenth of the flat limits (a slope too steep to speed up on is refused by the attitude
/// limits, not by a rate of zero).
struct SlopeLimits {
  double accel;
  double decel;
};
/// The same for a climb given by its grade, tan(climb) (negative downhill): what KEASL's inner
/// loop has from the contact plane, without trigonometry.
[[nodiscard]] inline SlopeLimits slopeLimitsOfGrade(double grade, const RobotModel& robot) {
  constexpr double kGravity = 9.80665;
  const double k = std::sqrt(1.0 + grade * grade);  // sin = grade / k, cos = 1 / k
  const double along = kGravity * grade / k;
  const double grip = kGravity * robot.terrain.traction / k;
  return {std::max(0.1 * robot.max_accel, std::min(robot.max_accel, grip - along)),
          std::max(0.1 * robot.max_decel, std::min(robot.max_decel, grip + along))};
}
[[nodiscard]] inline SlopeLimits slopeLimits(double climb, const RobotModel& robot) {
  return slopeLimitsOfGrade(std::tan(climb), robot);
}
/// The angle the robot climbs along the way it drives at `attitude` (forward: -pitch).
[[nodiscard]] inline double climbAngle(const Attitude& attitude, bool reverse) {
  return reverse ? attitude.pitch : -attitude.pitch;
}

/// The steepest slope (rad) of the ground in each cell: the angle of the elevation's gradient by
/// central differences over `baseline` metres each way (one cell at least; one-sided at unknown
/// cells and the edge; NaN where the cell is unknown). Row-major like the cells.
[[nodiscard]] std::vector<float> slopeAngles(const CostMap& map, double baseline = 0.0);

/// A 2D planner's view of the slopes, heading-independent: each cell costs what the steepest
/// slope under the robot standing there asks (slopeAngles over half the contact points' mean
/// spacing, the slope the wheels feel), 0 up to `free_slope`, rising linearly to 252 at
/// `lethal_slope`, lethal beyond (unknown elevation costs nothing); the larger of that and the
/// cell's own cost. A map without elevation comes back unchanged.
[[nodiscard]] CostMap withSlopeCost(const CostMap& map, const RobotModel& robot, double free_slope,
                                    double lethal_slope);

/// An elevation tile as `../shared/data/terrain/*.yaml` describes it: `image` (a 16-bit grayscale
/// PNG, row 0 the highest y), `resolution`, `origin` [x, y, yaw], and pixel v meaning
/// elevation_min + v / 65535 (elevation_max - elevation_min) metres. An 8-bit image maps 0..255
/// the same way; a 32-bit float image (TIFF) is metres as they are.
struct ElevationGrid {
  GridInfo info;
  std::vector<float> z;  ///< row-major from the lowest row, NaN unknown
};
/// Reads a tile; throws tseasl::Error naming the file and what is wrong.
[[nodiscard]] ElevationGrid loadElevation(const std::filesystem::path& yaml_path);
/// Writes a grid as a 16-bit PNG and its YAML (the same format); NaN becomes the lowest value.
void saveElevation(const ElevationGrid& grid, const std::filesystem::path& yaml_path);
/// `grid` sampled onto `map`'s cells (bilinear between the grid's cell centres, NaN outside it) as
/// the map's elevation layer, whatever the two resolutions.
void setElevationFrom(CostMap& map, const ElevationGrid& grid);

/// Seeded ground for generated worlds: rounded hills, long ridges and narrow gullies (Gaussian
/// features, summed) on a base elevation. Most slopes stay below about 25 degrees; where features
/// overlap some get steeper, as real ground does.
struct TerrainOptions {
  double relief = 5.0;         ///< m, the largest feature's height (gullies: half of it, downwards)
  double feature_size = 16.0;  ///< m, the typical width of a hill
  double base = 100.0;         ///< m, the elevation without features
  std::uint64_t seed = 1;
};
/// The elevation (one value per cell of `grid`, row-major from the lowest row).
[[nodiscard]] ElevationGrid generateTerrain(const GridInfo& grid, const TerrainOptions& options);

}  // namespace tseasl
