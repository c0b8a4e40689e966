#pragma once
// Trajectories: poses with arc length, curvature, speed, yaw rate and time per point, and how the
// robot moves between them: forward, in reverse, or turning in place. A trajectory is a sequence
// of motion segments (maximal runs of one direction, a turn in place also split where it changes
// its sense of rotation); the robot stops at rest between two segments (a cusp).

#include "tseasl/core/types.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace tseasl {

/// How the robot moves from the previous point to this one (at the first point: how it starts).
enum class Direction : std::uint8_t { kForward = 0, kReverse = 1, kTurnInPlace = 2 };
[[nodiscard]] const char* toString(Direction direction);

struct TrajectoryPoint {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;    ///< heading of the robot's body (rad), whichever way it drives
  double kappa = 0.0;  ///< change of heading per metre travelled (1/m, positive turning left)
  double s =
      0.0;  ///< distance travelled from the first point (m): never decreases; a turn in place adds none
  double v = 0.0;      ///< speed (m/s), negative while reversing, 0 in a turn in place
  double t = 0.0;      ///< time from the first point (s)
  double omega = 0.0;  ///< yaw rate (rad/s), positive turning left
  Direction direction = Direction::kForward;
  /// The attitude on the ground (terrain.hpp, REP 103): roll positive with the left side higher,
  /// pitch positive nose down; 0 on maps without elevation or where it is unknown.
  double roll = 0.0;
  double pitch = 0.0;

  [[nodiscard]] Vec2 position() const { return {x, y}; }
  [[nodiscard]] Pose2 pose() const { return {x, y, yaw}; }
};

class Trajectory {
 public:
  std::vector<TrajectoryPoint> points;

  Trajectory() = default;
  explicit Trajectory(std::vector<TrajectoryPoint> pts) : points(std::move(pts)) {}
  /// A forward trajectory through the given poses; arc length from the positions, curvature from
  /// the change of heading per metre; speeds and times zero.
  static Trajectory fromPoses(const std::vector<Pose2>& poses);

  [[nodiscard]] bool empty() const { return points.empty(); }
  [[nodiscard]] std::size_t size() const { return points.size(); }
  [[nodiscard]] double length() const { return points.empty() ? 0.0 : points.back().s; }
  [[nodiscard]] double duration() const { return points.empty() ? 0.0 : points.back().t; }
  [[nodiscard]] const TrajectoryPoint& front() const { return points.front(); }
  [[nodiscard]] const TrajectoryPoint& back() const { return points.back(); }

  /// A maximal run of one motion: points first..last (the first shared with the segment before).
  struct Segment {
    std::size_t first = 0;
    std::size_t last = 0;
    Direction direction = Direction::kForward;
  };
  /// The motion segments in order (one for a trajectory of fewer than two points).
  [[nodiscard]] std::vector<Segment> segments() const;
  /// The motion segment that holds the step from point k to k + 1.
  [[nodiscard]] Segment segmentOf(std::size_t k) const;
  /// True when every step is a forward one.
  [[nodiscard]] bool forwardOnly() const;
  /// Metres driven in reverse, and the number of turns in place (segments).
  [[nodiscard]] double reverseLength() const;
  [[nodiscard]] int turnsInPlace() const;

  /// Recomputes s from the positions (s of the first point = 0).
  void recomputeArcLength();
  /// Recomputes kappa as the central difference of heading over arc length within each motion
  /// segment (0 in a turn in place).
  void recomputeCurvature();
  /// Points every `ds` metres of arc length within each segment that drives (plus each segment's
  /// last point), all fields interpolated; turns in place are kept point for point, or dropped to
  /// their last point when `keep_turns` is false (sampling for distances between positions).
  [[nodiscard]] Trajectory resampled(double ds, bool keep_turns = true) const;
  /// The point at arc length s (clamped), all fields interpolated; where a turn in place stands at
  /// s, the point before the turn. For trajectories that do not change direction.
  [[nodiscard]] TrajectoryPoint interpolateAtArcLength(double s) const;
  /// Point k interpolated towards point k + 1 by `fraction` (the yaw by the shorter way).
  [[nodiscard]] TrajectoryPoint interpolate(std::size_t k, double fraction) const;

  /// Where the robot is along the trajectory: the step from point `segment` to `segment + 1` and
  /// the fraction of it.
  struct Projection {
    std::size_t segment = 0;
    double fraction = 0.0;
    double distance = 0.0;  ///< metres from the robot's position to the projection
    double s = 0.0;         ///< arc length of the projection
  };
  /// How close to the end of a motion segment the robot counts as having finished it, so that
  /// progress moves on past a cusp or a turn in place (the pure-pursuit follower stops within it).
  static constexpr double kCuspReach = 0.15;  ///< m of the segment left
  static constexpr double kTurnReach = 0.05;  ///< rad of the turn left
  /// The robot's progress, searched forward from step `from_segment` and never across the end of
  /// its motion segment until the robot has finished that segment (within kCuspReach or
  /// kTurnReach), so progress never jumps across a cusp or skips a turn in place. Along a segment
  /// that drives: the nearest point of its steps to the robot's position; in a turn in place, how
  /// far the robot's heading has turned. A trajectory that only drives forward is projected as a
  /// whole.
  [[nodiscard]] Projection project(const Pose2& pose, std::size_t from_segment = 0) const;
  /// The part from the projection to the end; s and t restart at 0 at the cut.
  [[nodiscard]] Trajectory trimmedAt(const Projection& at) const;
  /// The part from arc length s to the end (for trajectories that do not change direction).
  [[nodiscard]] Trajectory trimmedFrom(double s) const;
};

/// Point-to-polyline distance (m) from p to the trajectory's segments.
[[nodiscard]] double distanceToPolyline(const Trajectory& traj, const Vec2& p);

}  // namespace tseasl
