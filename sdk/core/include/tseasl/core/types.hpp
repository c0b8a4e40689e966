#pragma once
// Basic geometric types shared by every part of tseasl. Units: metres, radians, seconds.

#include <Eigen/Core>

#include <cmath>
#include <numbers>

namespace tseasl {

using Vec2 = Eigen::Vector2d;

/// A planar pose in the map frame: position (m) and heading yaw (rad, counter-clockwise from +x).
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;

  [[nodiscard]] Vec2 position() const { return {x, y}; }
  friend bool operator==(const Pose2&, const Pose2&) = default;
};

/// The robot's state as the planner sees it: a pose and its forward speed (m/s).
struct RobotState {
  Pose2 pose;
  double speed = 0.0;
};

/// The largest |speed| (m/s) a robot state may report. Far above any ground robot; it keeps
/// distances derived from a speed (braking, lookahead) finite and small enough to sample.
inline constexpr double kMaxStateSpeed = 100.0;

/// Wraps an angle to (-pi, pi].
[[nodiscard]] inline double normalizeAngle(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

/// Degrees from radians and back (configs and reports speak degrees; the code radians).
[[nodiscard]] constexpr double toDegrees(double rad) {
  return rad * 180.0 / std::numbers::pi;
}
[[nodiscard]] constexpr double fromDegrees(double deg) {
  return deg * std::numbers::pi / 180.0;
}

/// Smallest absolute difference between two headings (rad, in [0, pi]).
[[nodiscard]] inline double angleDistance(double a, double b) {
  return std::abs(normalizeAngle(a - b));
}

[[nodiscard]] inline bool isFinite(const Pose2& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw);
}

/// Integer cell coordinates: i is the column (x), j the row (y).
struct CellIndex {
  int i = 0;
  int j = 0;
  friend bool operator==(const CellIndex&, const CellIndex&) = default;
};

}  // namespace tseasl
