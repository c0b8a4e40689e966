#pragma once
// Trajectories: poses with arc length, curvature, speed and time per point.

#include "tseasl/core/types.hpp"

#include <cstddef>
#include <vector>

namespace tseasl {

struct TrajectoryPoint {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
  double kappa = 0.0;  ///< curvature (1/m, positive turning left)
  double s = 0.0;      ///< arc length from the first point (m)
  double v = 0.0;      ///< speed (m/s)
  double t = 0.0;      ///< time from the first point (s)

  [[nodiscard]] Vec2 position() const { return {x, y}; }
  [[nodiscard]] Pose2 pose() const { return {x, y, yaw}; }
};

class Trajectory {
 public:
  std::vector<TrajectoryPoint> points;

  Trajectory() = default;
  explicit Trajectory(std::vector<TrajectoryPoint> pts) : points(std::move(pts)) {}
  /// A trajectory through the given poses; arc length from the positions, curvature from the
  /// change of heading per metre; speeds and times zero.
  static Trajectory fromPoses(const std::vector<Pose2>& poses);

  [[nodiscard]] bool empty() const { return points.empty(); }
  [[nodiscard]] std::size_t size() const { return points.size(); }
  [[nodiscard]] double length() const { return points.empty() ? 0.0 : points.back().s; }
  [[nodiscard]] double duration() const { return points.empty() ? 0.0 : points.back().t; }
  [[nodiscard]] const TrajectoryPoint& front() const { return points.front(); }
  [[nodiscard]] const TrajectoryPoint& back() const { return points.back(); }

  /// Recomputes s from the positions (s of the first point = 0).
  void recomputeArcLength();
  /// Recomputes kappa as the central difference of heading over arc length.
  void recomputeCurvature();
  /// Points every `ds` metres of arc length (plus the last point), all fields interpolated.
  [[nodiscard]] Trajectory resampled(double ds) const;
  /// The point at arc length s (clamped), all fields interpolated.
  [[nodiscard]] TrajectoryPoint interpolateAtArcLength(double s) const;

  /// Projection of p onto the trajectory, searched from segment `from_segment` onwards so that
  /// progress along the trajectory is monotonic. Returns the segment index and the fraction.
  struct Projection {
    std::size_t segment = 0;
    double fraction = 0.0;
    double distance = 0.0;  ///< metres from p to the projection
    double s = 0.0;         ///< arc length of the projection
  };
  [[nodiscard]] Projection project(const Vec2& p, std::size_t from_segment = 0) const;
  /// The part from arc length s to the end; s and t restart at 0 at the cut.
  [[nodiscard]] Trajectory trimmedFrom(double s) const;
};

/// Point-to-polyline distance (m) from p to the trajectory's segments.
[[nodiscard]] double distanceToPolyline(const Trajectory& traj, const Vec2& p);

}  // namespace tseasl
